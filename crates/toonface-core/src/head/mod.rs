//! A face on a 3D shape: the head's mesh (an ellipsoid, a cylinder, or one
//! loaded from a file) with the face's texture coordinates on it, the
//! camera or projector that sees it, and the directions from its eyes to a
//! place in the room.
//!
//! Pure arithmetic in metres: the head's centre is the origin, +Y up, +Z
//! out of the face toward whoever stands in front of it, +X to the face's
//! left (the viewer's right): a right-handed frame, as glam's cameras
//! expect.
pub mod calibration;
pub mod camera;
pub mod gaze;
pub mod shape;
