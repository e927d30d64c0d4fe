//! SVG drawings to face designs (issue 17): shapes become polygons, and the
//! shapes a face is made of become its rig.
