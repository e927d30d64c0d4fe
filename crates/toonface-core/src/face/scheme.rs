//! The paper's facial coding scheme (section 3.1): the seven features, their
//! control points and the 21 one-dimensional motors.
//!
//! This is a fixed table, the same for every face. A face file only says where
//! the points rest and how far each motor may move them.
//!
//! Sides follow the face's own anatomy, as in FACS: the *right* eye is the
//! one on the viewer's left. Degrees (pupils and head) follow section 4.2:
//! `(0, 0)` looks straight out of the screen, positive is toward the viewer's
//! left and up.

use std::fmt;

/// Horizontal (0) or vertical (1), as in the protocol's `direction` field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Direction {
    Horizontal = 0,
    Vertical = 1,
}

impl Direction {
    /// The protocol number: 0 horizontal, 1 vertical.
    pub fn number(self) -> u8 {
        self as u8
    }

    /// The protocol number back to a direction.
    pub fn from_number(n: u8) -> Option<Direction> {
        match n {
            0 => Some(Direction::Horizontal),
            1 => Some(Direction::Vertical),
            _ => None,
        }
    }
}

/// The unit a motor is commanded in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Unit {
    /// 0 = the motor's min position, 100 = its max (brows, lids, mouth).
    Percent,
    /// Degrees from looking straight out of the screen (pupils, head).
    Degrees,
}

impl Unit {
    pub fn name(self) -> &'static str {
        match self {
            Unit::Percent => "percent",
            Unit::Degrees => "degrees",
        }
    }

    /// How a value in this unit is written after its number.
    pub fn suffix(self) -> &'static str {
        match self {
            Unit::Percent => " %",
            Unit::Degrees => "°",
        }
    }
}

/// Every control point of a face: the paper's numbered points 1 to 17, the
/// four eye corners (which belong to the eyes but never move), and the
/// points of the features beyond the paper's seven ([`Part`]): the nose's
/// tip and wings (18 to 20), each ear's tip (21, 22) and its base, which
/// never moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ControlPoint {
    Brm,
    Brc,
    Brl,
    Blm,
    Blc,
    Bll,
    Eru,
    Elu,
    Erl,
    Ell,
    Mt,
    Mb,
    Mr,
    Ml,
    Pl,
    Pr,
    H,
    ErIn,
    ErOut,
    ElIn,
    ElOut,
    Nt,
    Nr,
    Nl,
    Ear,
    Eal,
    EarBase,
    EalBase,
}

impl ControlPoint {
    pub const COUNT: usize = 28;

    pub const ALL: [ControlPoint; ControlPoint::COUNT] = [
        ControlPoint::Brm,
        ControlPoint::Brc,
        ControlPoint::Brl,
        ControlPoint::Blm,
        ControlPoint::Blc,
        ControlPoint::Bll,
        ControlPoint::Eru,
        ControlPoint::Elu,
        ControlPoint::Erl,
        ControlPoint::Ell,
        ControlPoint::Mt,
        ControlPoint::Mb,
        ControlPoint::Mr,
        ControlPoint::Ml,
        ControlPoint::Pl,
        ControlPoint::Pr,
        ControlPoint::H,
        ControlPoint::ErIn,
        ControlPoint::ErOut,
        ControlPoint::ElIn,
        ControlPoint::ElOut,
        ControlPoint::Nt,
        ControlPoint::Nr,
        ControlPoint::Nl,
        ControlPoint::Ear,
        ControlPoint::Eal,
        ControlPoint::EarBase,
        ControlPoint::EalBase,
    ];

    pub fn index(self) -> usize {
        self as usize
    }

    /// The name used in face files.
    pub fn code(self) -> &'static str {
        match self {
            ControlPoint::Brm => "Brm",
            ControlPoint::Brc => "Brc",
            ControlPoint::Brl => "Brl",
            ControlPoint::Blm => "Blm",
            ControlPoint::Blc => "Blc",
            ControlPoint::Bll => "Bll",
            ControlPoint::Eru => "Eru",
            ControlPoint::Elu => "Elu",
            ControlPoint::Erl => "Erl",
            ControlPoint::Ell => "Ell",
            ControlPoint::Mt => "Mt",
            ControlPoint::Mb => "Mb",
            ControlPoint::Mr => "Mr",
            ControlPoint::Ml => "Ml",
            ControlPoint::Pl => "Pl",
            ControlPoint::Pr => "Pr",
            ControlPoint::H => "H",
            ControlPoint::ErIn => "Er_in",
            ControlPoint::ErOut => "Er_out",
            ControlPoint::ElIn => "El_in",
            ControlPoint::ElOut => "El_out",
            ControlPoint::Nt => "Nt",
            ControlPoint::Nr => "Nr",
            ControlPoint::Nl => "Nl",
            ControlPoint::Ear => "Ear",
            ControlPoint::Eal => "Eal",
            ControlPoint::EarBase => "Ear_base",
            ControlPoint::EalBase => "Eal_base",
        }
    }

    /// The point's number: the paper's 1 to 17, then 18 to 22 for the
    /// nose and ears. Points that never move (eye corners, ear bases) have
    /// none.
    pub fn number(self) -> Option<u8> {
        match self.index() {
            i @ 0..17 => Some(i as u8 + 1),
            i @ 21..26 => Some(i as u8 - 3),
            _ => None,
        }
    }

    /// The part of the face the point belongs to.
    pub fn part(self) -> Part {
        match self {
            ControlPoint::Nt | ControlPoint::Nr | ControlPoint::Nl => Part::Nose,
            ControlPoint::Ear
            | ControlPoint::Eal
            | ControlPoint::EarBase
            | ControlPoint::EalBase => Part::Ears,
            _ => Part::Paper,
        }
    }

    /// The same point on the other side of the face (None on the axis:
    /// `Mt`, `Mb`, `H`, `Nt`).
    pub fn mirror(self) -> Option<ControlPoint> {
        use ControlPoint as P;
        let pairs = [
            (P::Brm, P::Blm),
            (P::Brc, P::Blc),
            (P::Brl, P::Bll),
            (P::Eru, P::Elu),
            (P::Erl, P::Ell),
            (P::Mr, P::Ml),
            (P::Pr, P::Pl),
            (P::ErIn, P::ElIn),
            (P::ErOut, P::ElOut),
            (P::Nr, P::Nl),
            (P::Ear, P::Eal),
            (P::EarBase, P::EalBase),
        ];
        pairs.iter().find_map(|&(r, l)| {
            if self == r {
                Some(l)
            } else if self == l {
                Some(r)
            } else {
                None
            }
        })
    }

    /// The feature whose lines the point is on (H, the head's, has none).
    pub fn feature(self) -> Option<Feature> {
        Feature::ALL
            .into_iter()
            .find(|f| f.chains().iter().any(|c| c.contains(&self)))
    }

    pub fn from_code(code: &str) -> Option<ControlPoint> {
        ControlPoint::ALL.into_iter().find(|p| p.code() == code)
    }

    /// A point's number back to the point.
    pub fn from_number(n: u8) -> Option<ControlPoint> {
        ControlPoint::ALL
            .into_iter()
            .find(|p| p.number() == Some(n))
    }

    /// The motor that moves this point in `dir`, if it moves that way.
    pub fn motor(self, dir: Direction) -> Option<Motor> {
        Motor::ALL
            .into_iter()
            .find(|m| m.point() == self && m.direction() == dir)
    }
}

impl fmt::Display for ControlPoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.code())
    }
}

/// The one-dimensional motors: the paper's 21, ordered by control point
/// then direction, then the nose's five and the ears' four.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Motor {
    Brm,
    Brc,
    Brl,
    Blm,
    Blc,
    Bll,
    Eru,
    Elu,
    Erl,
    Ell,
    Mb,
    Mrh,
    Mrv,
    Mlh,
    Mlv,
    Plh,
    Plv,
    Prh,
    Prv,
    Hh,
    Hv,
    Nt,
    Nrh,
    Nrv,
    Nlh,
    Nlv,
    Earh,
    Earv,
    Ealh,
    Ealv,
}

impl Motor {
    pub const COUNT: usize = 30;

    /// The paper's 21 motors, the first of [`Motor::ALL`].
    pub const PAPER: usize = 21;

    pub const ALL: [Motor; Motor::COUNT] = [
        Motor::Brm,
        Motor::Brc,
        Motor::Brl,
        Motor::Blm,
        Motor::Blc,
        Motor::Bll,
        Motor::Eru,
        Motor::Elu,
        Motor::Erl,
        Motor::Ell,
        Motor::Mb,
        Motor::Mrh,
        Motor::Mrv,
        Motor::Mlh,
        Motor::Mlv,
        Motor::Plh,
        Motor::Plv,
        Motor::Prh,
        Motor::Prv,
        Motor::Hh,
        Motor::Hv,
        Motor::Nt,
        Motor::Nrh,
        Motor::Nrv,
        Motor::Nlh,
        Motor::Nlv,
        Motor::Earh,
        Motor::Earv,
        Motor::Ealh,
        Motor::Ealv,
    ];

    pub fn index(self) -> usize {
        self as usize
    }

    /// The paper's code, e.g. `Brl`.
    pub fn code(self) -> &'static str {
        match self {
            Motor::Brm => "Brm",
            Motor::Brc => "Brc",
            Motor::Brl => "Brl",
            Motor::Blm => "Blm",
            Motor::Blc => "Blc",
            Motor::Bll => "Bll",
            Motor::Eru => "Eru",
            Motor::Elu => "Elu",
            Motor::Erl => "Erl",
            Motor::Ell => "Ell",
            Motor::Mb => "Mb",
            Motor::Mrh => "Mrh",
            Motor::Mrv => "Mrv",
            Motor::Mlh => "Mlh",
            Motor::Mlv => "Mlv",
            Motor::Plh => "Plh",
            Motor::Plv => "Plv",
            Motor::Prh => "Prh",
            Motor::Prv => "Prv",
            Motor::Hh => "Hh",
            Motor::Hv => "Hv",
            Motor::Nt => "Nt",
            Motor::Nrh => "Nrh",
            Motor::Nrv => "Nrv",
            Motor::Nlh => "Nlh",
            Motor::Nlv => "Nlv",
            Motor::Earh => "Earh",
            Motor::Earv => "Earv",
            Motor::Ealh => "Ealh",
            Motor::Ealv => "Ealv",
        }
    }

    /// What the motor does, in words.
    pub fn description(self) -> &'static str {
        match self {
            Motor::Brm => "brow right medial",
            Motor::Brc => "brow right central",
            Motor::Brl => "brow right lateral",
            Motor::Blm => "brow left medial",
            Motor::Blc => "brow left central",
            Motor::Bll => "brow left lateral",
            Motor::Eru => "eye right upper lid",
            Motor::Elu => "eye left upper lid",
            Motor::Erl => "eye right lower lid",
            Motor::Ell => "eye left lower lid",
            Motor::Mb => "mouth bottom",
            Motor::Mrh => "mouth right corner, horizontal",
            Motor::Mrv => "mouth right corner, vertical",
            Motor::Mlh => "mouth left corner, horizontal",
            Motor::Mlv => "mouth left corner, vertical",
            Motor::Plh => "pupil left, horizontal",
            Motor::Plv => "pupil left, vertical",
            Motor::Prh => "pupil right, horizontal",
            Motor::Prv => "pupil right, vertical",
            Motor::Hh => "head turn",
            Motor::Hv => "head nod",
            Motor::Nt => "nose tip",
            Motor::Nrh => "nose right wing, horizontal",
            Motor::Nrv => "nose right wing, vertical",
            Motor::Nlh => "nose left wing, horizontal",
            Motor::Nlv => "nose left wing, vertical",
            Motor::Earh => "ear right tip, horizontal",
            Motor::Earv => "ear right tip, vertical",
            Motor::Ealh => "ear left tip, horizontal",
            Motor::Ealv => "ear left tip, vertical",
        }
    }

    /// Like [`Motor::from_code`], with the error every reader of motor
    /// codes reports.
    pub fn parse(code: &str) -> Result<Motor, UnknownMotor> {
        Motor::from_code(code).ok_or_else(|| UnknownMotor(code.to_string()))
    }

    /// The exact code only, as face files must write it.
    pub fn parse_exact(code: &str) -> Result<Motor, UnknownMotor> {
        Motor::ALL
            .into_iter()
            .find(|m| m.code() == code)
            .ok_or_else(|| UnknownMotor(code.to_string()))
    }

    /// Accepts the exact code; also any capitalisation (`bll`, `BLL`), since
    /// the paper itself writes `BlL`.
    pub fn from_code(code: &str) -> Option<Motor> {
        Motor::ALL
            .into_iter()
            .find(|m| m.code() == code)
            .or_else(|| {
                Motor::ALL
                    .into_iter()
                    .find(|m| m.code().eq_ignore_ascii_case(code))
            })
    }

    /// The control point this motor moves.
    /// The same motor on the other side of the face (its point's mirror,
    /// the same direction); None for motors on the axis and the head's.
    pub fn mirror(self) -> Option<Motor> {
        if self.unit() == Unit::Degrees && self.point() == ControlPoint::H {
            return None;
        }
        let p = self.point().mirror()?;
        Motor::ALL
            .into_iter()
            .find(|m| m.point() == p && m.direction() == self.direction())
    }

    pub fn point(self) -> ControlPoint {
        use ControlPoint as P;
        match self {
            Motor::Brm => P::Brm,
            Motor::Brc => P::Brc,
            Motor::Brl => P::Brl,
            Motor::Blm => P::Blm,
            Motor::Blc => P::Blc,
            Motor::Bll => P::Bll,
            Motor::Eru => P::Eru,
            Motor::Elu => P::Elu,
            Motor::Erl => P::Erl,
            Motor::Ell => P::Ell,
            Motor::Mb => P::Mb,
            Motor::Mrh | Motor::Mrv => P::Mr,
            Motor::Mlh | Motor::Mlv => P::Ml,
            Motor::Plh | Motor::Plv => P::Pl,
            Motor::Prh | Motor::Prv => P::Pr,
            Motor::Hh | Motor::Hv => P::H,
            Motor::Nt => P::Nt,
            Motor::Nrh | Motor::Nrv => P::Nr,
            Motor::Nlh | Motor::Nlv => P::Nl,
            Motor::Earh | Motor::Earv => P::Ear,
            Motor::Ealh | Motor::Ealv => P::Eal,
        }
    }

    /// The part of the face the motor moves.
    pub fn part(self) -> Part {
        self.point().part()
    }

    /// The control point number (1 to 22) of the point it moves.
    pub fn point_number(self) -> u8 {
        // Every motor's point is one of the numbered points.
        self.point().number().unwrap_or(0)
    }

    pub fn direction(self) -> Direction {
        match self {
            Motor::Mrh
            | Motor::Mlh
            | Motor::Plh
            | Motor::Prh
            | Motor::Hh
            | Motor::Nrh
            | Motor::Nlh
            | Motor::Earh
            | Motor::Ealh => Direction::Horizontal,
            _ => Direction::Vertical,
        }
    }

    pub fn unit(self) -> Unit {
        match self {
            Motor::Plh | Motor::Plv | Motor::Prh | Motor::Prv | Motor::Hh | Motor::Hv => {
                Unit::Degrees
            }
            _ => Unit::Percent,
        }
    }

    /// The motor addressed by the protocol's `CONTROLPOINT DIRECTION` pair.
    pub fn from_point_direction(point: u8, dir: u8) -> Option<Motor> {
        let point = ControlPoint::from_number(point)?;
        point.motor(Direction::from_number(dir)?)
    }
}

impl fmt::Display for Motor {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.code())
    }
}

/// The seven features of section 3.1, then the nose and the two ears,
/// which a face may have ([`Part`]).
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    strum::IntoStaticStr,
    strum::EnumString,
)]
#[strum(serialize_all = "snake_case")]
pub enum Feature {
    BrowRight,
    BrowLeft,
    EyeRight,
    EyeLeft,
    PupilRight,
    PupilLeft,
    Mouth,
    Nose,
    EarRight,
    EarLeft,
}

impl Feature {
    pub const COUNT: usize = 10;

    pub const ALL: [Feature; Feature::COUNT] = [
        Feature::BrowRight,
        Feature::BrowLeft,
        Feature::EyeRight,
        Feature::EyeLeft,
        Feature::PupilRight,
        Feature::PupilLeft,
        Feature::Mouth,
        Feature::Nose,
        Feature::EarRight,
        Feature::EarLeft,
    ];

    pub fn index(self) -> usize {
        self as usize
    }

    /// The name used in face files.
    /// Its name in files, scripts and on the wire.
    pub fn name(self) -> &'static str {
        self.into()
    }

    pub fn from_name(name: &str) -> Option<Feature> {
        name.parse().ok()
    }

    /// The feature's lines: each chain is a run of control points joined by
    /// lines (Figures 4–6, 10). Brows have one chain; eyes and the mouth an
    /// upper and a lower chain sharing their corners; pupils a single point.
    /// Points are listed here in anatomical order; the rig sorts them left to
    /// right by where the face puts them.
    pub fn chains(self) -> &'static [&'static [ControlPoint]] {
        use ControlPoint as P;
        match self {
            Feature::BrowRight => &[&[P::Brm, P::Brc, P::Brl]],
            Feature::BrowLeft => &[&[P::Blm, P::Blc, P::Bll]],
            Feature::EyeRight => &[&[P::ErIn, P::Eru, P::ErOut], &[P::ErIn, P::Erl, P::ErOut]],
            Feature::EyeLeft => &[&[P::ElIn, P::Elu, P::ElOut], &[P::ElIn, P::Ell, P::ElOut]],
            Feature::PupilRight => &[&[P::Pr]],
            Feature::PupilLeft => &[&[P::Pl]],
            Feature::Mouth => &[&[P::Mr, P::Mt, P::Ml], &[P::Mr, P::Mb, P::Ml]],
            Feature::Nose => &[&[P::Nr, P::Nt, P::Nl]],
            Feature::EarRight => &[&[P::EarBase, P::Ear]],
            Feature::EarLeft => &[&[P::EalBase, P::Eal]],
        }
    }

    /// The same feature on the other side (the mouth and nose are their
    /// own).
    pub fn mirror(self) -> Feature {
        match self {
            Feature::BrowRight => Feature::BrowLeft,
            Feature::BrowLeft => Feature::BrowRight,
            Feature::EyeRight => Feature::EyeLeft,
            Feature::EyeLeft => Feature::EyeRight,
            Feature::PupilRight => Feature::PupilLeft,
            Feature::PupilLeft => Feature::PupilRight,
            Feature::EarRight => Feature::EarLeft,
            Feature::EarLeft => Feature::EarRight,
            f => f,
        }
    }

    /// The part of the face the feature is.
    pub fn part(self) -> Part {
        match self {
            Feature::Nose => Part::Nose,
            Feature::EarRight | Feature::EarLeft => Part::Ears,
            _ => Part::Paper,
        }
    }

    /// An ear: its polygons turn about its base toward its tip instead of
    /// following lines ([`crate::face::rig`]).
    pub fn is_ear(self) -> bool {
        matches!(self, Feature::EarRight | Feature::EarLeft)
    }
}

/// The parts of a face: the paper's seven features, which every face has,
/// and the features it may have beyond them. A face file that gives a
/// part's control points and motors has that part.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Part {
    Paper,
    /// A nose: its tip moves up and down, its wings (the nostrils' sides)
    /// both ways: a wrinkle (AU 9), flared or narrowed nostrils (AU 38, 39).
    Nose,
    /// Two ears, each turning about its fixed base as its tip moves: pricked,
    /// drooped, laid back.
    Ears,
}

impl Part {
    /// The parts a face may or may not have.
    pub const OPTIONAL: [Part; 2] = [Part::Nose, Part::Ears];

    pub fn name(self) -> &'static str {
        match self {
            Part::Paper => "face",
            Part::Nose => "nose",
            Part::Ears => "ears",
        }
    }

    /// The part as a sentence names it: "a nose", "ears".
    pub fn noun(self) -> &'static str {
        match self {
            Part::Paper => "the paper's features",
            Part::Nose => "a nose",
            Part::Ears => "ears",
        }
    }

    pub fn from_name(name: &str) -> Option<Part> {
        Part::OPTIONAL.into_iter().find(|p| p.name() == name)
    }

    /// Its control points, as face files list them.
    pub fn points(self) -> impl Iterator<Item = ControlPoint> {
        ControlPoint::ALL
            .into_iter()
            .filter(move |p| p.part() == self)
    }

    /// Its motors.
    pub fn motors(self) -> impl Iterator<Item = Motor> {
        Motor::ALL.into_iter().filter(move |m| m.part() == self)
    }
}

impl fmt::Display for Feature {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A motor code that names no motor; says which codes there are.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown motor {0:?}; the motors are {list}", list = Motor::ALL.map(Motor::code).join(", "))]
pub struct UnknownMotor(pub String);

/// A motor serializes as its code (`"Brl"`), as the protocol writes it.
impl serde::Serialize for Motor {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.code())
    }
}

impl<'de> serde::Deserialize<'de> for Motor {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Motor, D::Error> {
        let code = <std::borrow::Cow<'de, str>>::deserialize(d)?;
        Motor::parse(&code).map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Section 3.1's list, transcribed from the paper (with its 15/16 typo
    /// for the pupils read as the figure shows: 15 left, 16 right), and not
    /// from this module's own tables.
    const PAPER: [(&str, u8, u8); 21] = [
        ("Brl", 3, 1),
        ("Brc", 2, 1),
        ("Brm", 1, 1),
        ("Bll", 6, 1),
        ("Blc", 5, 1),
        ("Blm", 4, 1),
        ("Eru", 7, 1),
        ("Erl", 9, 1),
        ("Elu", 8, 1),
        ("Ell", 10, 1),
        ("Plh", 15, 0),
        ("Plv", 15, 1),
        ("Prh", 16, 0),
        ("Prv", 16, 1),
        ("Mlh", 14, 0),
        ("Mlv", 14, 1),
        ("Mrh", 13, 0),
        ("Mrv", 13, 1),
        ("Mb", 12, 1),
        ("Hh", 17, 0),
        ("Hv", 17, 1),
    ];

    #[test]
    fn every_motor_is_where_the_paper_puts_it() {
        for (code, cp, dir) in PAPER {
            let m = Motor::from_code(code).unwrap_or_else(|| panic!("{code} is a motor"));
            assert_eq!(
                (m.point_number(), m.direction().number()),
                (cp, dir),
                "{code}"
            );
            assert_eq!(Motor::from_point_direction(cp, dir), Some(m), "{code}");
        }
        let mut codes: Vec<&str> = PAPER.iter().map(|p| p.0).collect();
        codes.sort();
        codes.dedup();
        assert_eq!(codes.len(), Motor::PAPER, "21 different motors");
        // They come first, in the order they always had.
        assert!(
            Motor::ALL[..Motor::PAPER]
                .iter()
                .all(|m| m.part() == Part::Paper)
        );
        assert!(
            Motor::ALL[Motor::PAPER..]
                .iter()
                .all(|m| m.part() != Part::Paper)
        );
    }

    /// The table beyond the paper's, as `faces/README.md` documents it.
    const BEYOND: [(&str, u8, u8, &str); 9] = [
        ("Nt", 18, 1, "Nt"),
        ("Nrh", 19, 0, "Nr"),
        ("Nrv", 19, 1, "Nr"),
        ("Nlh", 20, 0, "Nl"),
        ("Nlv", 20, 1, "Nl"),
        ("Earh", 21, 0, "Ear"),
        ("Earv", 21, 1, "Ear"),
        ("Ealh", 22, 0, "Eal"),
        ("Ealv", 22, 1, "Eal"),
    ];

    #[test]
    fn the_nose_and_ears_extend_the_table_without_changing_it() {
        for (code, cp, dir, point) in BEYOND {
            let m = Motor::parse_exact(code).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!((m.point_number(), m.direction().number()), (cp, dir));
            assert_eq!(Motor::from_point_direction(cp, dir), Some(m));
            assert_eq!(m.point().code(), point);
            assert_eq!(m.unit(), Unit::Percent);
            assert_ne!(m.part(), Part::Paper);
        }
        // The paper's points keep their numbers; the ears' bases, like the
        // eye corners, have none.
        for n in 1..=17 {
            assert_eq!(
                ControlPoint::from_number(n).map(|p| p.index()),
                Some(n as usize - 1)
            );
        }
        assert_eq!(ControlPoint::EarBase.number(), None);
        assert_eq!(ControlPoint::from_number(23), None);
        assert_eq!(Part::Nose.motors().count(), 5);
        assert_eq!(Part::Ears.motors().count(), 4);
        assert_eq!(Part::Ears.points().count(), 4);
        // No new code reads as an old one in any capitalisation.
        for m in &Motor::ALL[Motor::PAPER..] {
            let same: Vec<_> = Motor::ALL
                .iter()
                .filter(|o| o.code().eq_ignore_ascii_case(m.code()))
                .collect();
            assert_eq!(same, [m]);
        }
    }

    #[test]
    fn table_matches_the_paper() {
        // Section 4.2's example: control point 3, vertical, is Brl.
        assert_eq!(Motor::from_point_direction(3, 1), Some(Motor::Brl));
        assert_eq!(Motor::from_point_direction(3, 0), None);
        // The paper's table has 15 and 16 the wrong way round: 15 is the
        // left pupil, 16 the right.
        assert_eq!(Motor::from_point_direction(15, 0), Some(Motor::Plh));
        assert_eq!(Motor::from_point_direction(16, 1), Some(Motor::Prv));
        assert_eq!(Motor::from_point_direction(17, 0), Some(Motor::Hh));
        assert_eq!(
            Motor::from_point_direction(11, 1),
            None,
            "mouth top never moves"
        );
        assert_eq!(Motor::from_point_direction(18, 0), None);
        assert_eq!(Motor::from_point_direction(0, 0), None);
        for (i, m) in Motor::ALL.into_iter().enumerate() {
            assert_eq!(m.index(), i);
            assert_eq!(Motor::from_code(m.code()), Some(m));
            assert_eq!(
                Motor::from_point_direction(m.point_number(), m.direction().number()),
                Some(m)
            );
        }
        for (i, p) in ControlPoint::ALL.into_iter().enumerate() {
            assert_eq!(p.index(), i);
            assert_eq!(ControlPoint::from_code(p.code()), Some(p));
        }
        assert_eq!(Motor::from_code("BlL"), Some(Motor::Bll));
        let percent = Motor::ALL
            .iter()
            .filter(|m| m.unit() == Unit::Percent)
            .count();
        assert_eq!(percent, 15 + 9);
    }
}
