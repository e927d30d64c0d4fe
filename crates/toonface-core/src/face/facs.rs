//! FACS on the ToonFace scheme (section 5 of the paper): action units as
//! motor offsets at full intensity, and expressions as sets of action-unit
//! intensities (the EMFACS prototypes by default).
//!
//! Offsets are in each motor's own units: percentage points of its range
//! for percent motors (so the defaults fit every face), degrees for the
//! pupils and the head. Which motors approximate which unit follows the
//! paper: AU 1 and 4 are the medial brow points (`Bm`), AU 2 the central
//! and lateral ones, AU 5/7/41-46 the lids, AU 15/25/26/27 the lower lip and
//! corners, AU 12/14/20 the corners; what the scheme cannot show (AU 9 and
//! 10 on a face with no nose; AU 16's lip) is approximated by the nearest
//! motors and says so. A face with a nose wrinkles it for AU 9 and 10 and
//! has AU 38 and 39; a face with ears has the ear action descriptors of
//! CatFACS and EquiFACS (EAD 101, 103, 104, 105).
//! A face file can replace any unit's offsets and add expressions
//! (`faces/README.md`). Pure.

use std::collections::BTreeMap;
use std::fmt;

use super::{Motor, Parts};

/// One action unit: what it moves, by how much at full intensity.
#[derive(Debug, Clone, PartialEq)]
pub struct ActionUnit {
    pub number: u8,
    pub name: String,
    pub offsets: Vec<(Motor, f32)>,
}

/// Which side of the face an action applies to (FACS's `R`/`L` prefix).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Side {
    Both,
    /// The face's own right (the viewer's left).
    Right,
    Left,
}

/// One term of a combination: `R12D` is AU 12, right side, at 80 %.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Term {
    pub unit: u8,
    pub side: Side,
    /// 0..=1.
    pub intensity: f32,
}

/// Action units with intensities, as in `1+2+5B+R12`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Combination(pub Vec<Term>);

/// Why a combination does not parse.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct CombinationError(pub String);

impl Combination {
    /// `1+2+5`, each term `[R|L]NUMBER[A-E]` (FACS intensities: A trace
    /// 20 %, B 40 %, C 60 %, D 80 %, E maximum; none: 100 %).
    pub fn parse(s: &str) -> Result<Combination, CombinationError> {
        let mut terms = Vec::new();
        for t in s.split('+') {
            let t = t.trim();
            let (side, rest) = match t.chars().next() {
                Some('R' | 'r') => (Side::Right, &t[1..]),
                Some('L' | 'l') => (Side::Left, &t[1..]),
                _ => (Side::Both, t),
            };
            let digits = rest.chars().take_while(char::is_ascii_digit).count();
            let (number, letter) = rest.split_at(digits);
            let unit: u8 = number.parse().map_err(|_| {
                CombinationError(format!(
                    "{t:?} is not an action unit; expected a number such as 12, R12 or 12C"
                ))
            })?;
            let intensity = match letter {
                "" | "E" | "e" => 1.0,
                "A" | "a" => 0.2,
                "B" | "b" => 0.4,
                "C" | "c" => 0.6,
                "D" | "d" => 0.8,
                _ => {
                    return Err(CombinationError(format!(
                        "{t:?} has an unknown intensity; the intensity after the number is one of A B C D E"
                    )));
                }
            };
            terms.push(Term {
                unit,
                side,
                intensity,
            });
        }
        Ok(Combination(terms))
    }
}

impl fmt::Display for Combination {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, t) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str("+")?;
            }
            match t.side {
                Side::Both => {}
                Side::Right => f.write_str("R")?,
                Side::Left => f.write_str("L")?,
            }
            write!(f, "{}", t.unit)?;
            let letter = match (t.intensity * 5.0).round() as i32 {
                1 => "A",
                2 => "B",
                3 => "C",
                4 => "D",
                _ => "",
            };
            f.write_str(letter)?;
        }
        Ok(())
    }
}

/// Which side a motor is on (None: the mouth's bottom, the head).
pub fn side_of(m: Motor) -> Option<Side> {
    use Motor as M;
    match m {
        M::Brm | M::Brc | M::Brl | M::Eru | M::Erl | M::Mrh | M::Mrv | M::Prh | M::Prv => {
            Some(Side::Right)
        }
        M::Blm | M::Blc | M::Bll | M::Elu | M::Ell | M::Mlh | M::Mlv | M::Plh | M::Plv => {
            Some(Side::Left)
        }
        M::Nrh | M::Nrv | M::Earh | M::Earv => Some(Side::Right),
        M::Nlh | M::Nlv | M::Ealh | M::Ealv => Some(Side::Left),
        M::Mb | M::Hh | M::Hv | M::Nt => None,
    }
}

/// A face's action units and expressions.
#[derive(Debug, Clone, PartialEq)]
pub struct Facs {
    pub units: BTreeMap<u8, ActionUnit>,
    pub expressions: BTreeMap<String, Combination>,
}

impl Default for Facs {
    fn default() -> Facs {
        Facs::scheme()
    }
}

/// One row of the scheme's table: number, name, offsets.
type UnitRow = (u8, &'static str, &'static [(Motor, f32)]);

/// The EMFACS prototypes, and other names they go by.
pub const EXPRESSIONS: [(&str, &str, &[&str]); 7] = [
    ("happy", "6C+12", &["happiness", "joy", "smile"]),
    ("sad", "1+4B+15", &["sadness"]),
    ("surprised", "1+2+5+26", &["surprise"]),
    ("afraid", "1+2+4C+5+20+26B", &["fear", "scared"]),
    ("angry", "4+5+7+23", &["anger"]),
    ("disgusted", "9+15+16", &["disgust"]),
    ("contempt", "R12C+R14", &["contemptuous", "smirk"]),
];

/// The scheme's action units (see the module docs): number, name, offsets.
const SCHEME: [UnitRow; 31] = {
    use Motor as M;
    [
        (
            1,
            "inner brow raiser",
            &[
                (M::Brm, 45.0),
                (M::Blm, 45.0),
                (M::Brc, 15.0),
                (M::Blc, 15.0),
            ],
        ),
        (
            2,
            "outer brow raiser",
            &[
                (M::Brl, 45.0),
                (M::Bll, 45.0),
                (M::Brc, 25.0),
                (M::Blc, 25.0),
            ],
        ),
        (
            4,
            "brow lowerer",
            &[
                (M::Brm, -40.0),
                (M::Blm, -40.0),
                (M::Brc, -15.0),
                (M::Blc, -15.0),
                (M::Brl, -5.0),
                (M::Bll, -5.0),
            ],
        ),
        (5, "upper lid raiser", &[(M::Eru, 15.0), (M::Elu, 15.0)]),
        (
            6,
            "cheek raiser (the lower lids rise)",
            &[(M::Erl, 25.0), (M::Ell, 25.0)],
        ),
        (
            7,
            "lid tightener",
            &[
                (M::Erl, 35.0),
                (M::Ell, 35.0),
                (M::Eru, -15.0),
                (M::Elu, -15.0),
            ],
        ),
        (
            9,
            "nose wrinkler (no nose: brows down, lids narrowed)",
            &[
                (M::Brm, -25.0),
                (M::Blm, -25.0),
                (M::Brc, -10.0),
                (M::Blc, -10.0),
                (M::Erl, 20.0),
                (M::Ell, 20.0),
            ],
        ),
        (
            10,
            "upper lip raiser (no nose: the corners rise)",
            &[(M::Mrv, 15.0), (M::Mlv, 15.0)],
        ),
        (
            12,
            "lip corner puller",
            &[
                (M::Mrv, 40.0),
                (M::Mlv, 40.0),
                (M::Mrh, -20.0),
                (M::Mlh, 20.0),
            ],
        ),
        (
            14,
            "dimpler",
            &[
                (M::Mrh, -12.0),
                (M::Mlh, 12.0),
                (M::Mrv, 10.0),
                (M::Mlv, 10.0),
            ],
        ),
        (
            15,
            "lip corner depressor (the lower lip closes up under it)",
            &[(M::Mrv, -35.0), (M::Mlv, -35.0), (M::Mb, 30.0)],
        ),
        (16, "lower lip depressor", &[(M::Mb, -15.0)]),
        (
            20,
            "lip stretcher",
            &[
                (M::Mrh, -40.0),
                (M::Mlh, 40.0),
                (M::Mrv, -20.0),
                (M::Mlv, -20.0),
            ],
        ),
        (
            23,
            "lip tightener",
            &[(M::Mrh, 25.0), (M::Mlh, -25.0), (M::Mb, 20.0)],
        ),
        (25, "lips part", &[(M::Mb, -15.0)]),
        (26, "jaw drop", &[(M::Mb, -35.0)]),
        (
            27,
            "mouth stretch",
            &[(M::Mb, -60.0), (M::Mrh, 15.0), (M::Mlh, -15.0)],
        ),
        (41, "lid droop", &[(M::Eru, -30.0), (M::Elu, -30.0)]),
        (42, "slit", &[(M::Eru, -60.0), (M::Elu, -60.0)]),
        (43, "eyes closed", &[(M::Eru, -100.0), (M::Elu, -100.0)]),
        (
            44,
            "squint",
            &[
                (M::Eru, -25.0),
                (M::Elu, -25.0),
                (M::Erl, 30.0),
                (M::Ell, 30.0),
            ],
        ),
        (45, "blink", &[(M::Eru, -100.0), (M::Elu, -100.0)]),
        (46, "wink", &[(M::Eru, -100.0)]),
        (51, "head turn left", &[(M::Hh, -30.0)]),
        (52, "head turn right", &[(M::Hh, 30.0)]),
        (53, "head up", &[(M::Hv, 20.0)]),
        (54, "head down", &[(M::Hv, -20.0)]),
        (61, "eyes turn left", &[(M::Prh, -25.0), (M::Plh, -25.0)]),
        (62, "eyes turn right", &[(M::Prh, 25.0), (M::Plh, 25.0)]),
        (63, "eyes up", &[(M::Prv, 20.0), (M::Plv, 20.0)]),
        (64, "eyes down", &[(M::Prv, -20.0), (M::Plv, -20.0)]),
    ]
};

/// The units a face with a nose has instead of, or beside, the scheme's:
/// the nose wrinkles (its tip and wings rise) and its nostrils flare.
const NOSE: [UnitRow; 4] = {
    use Motor as M;
    [
        (
            9,
            "nose wrinkler",
            &[
                (M::Nt, 35.0),
                (M::Nrv, 55.0),
                (M::Nlv, 55.0),
                (M::Nrh, 15.0),
                (M::Nlh, -15.0),
                (M::Brm, -15.0),
                (M::Blm, -15.0),
                (M::Erl, 15.0),
                (M::Ell, 15.0),
            ],
        ),
        (
            10,
            "upper lip raiser",
            &[
                (M::Nrv, 30.0),
                (M::Nlv, 30.0),
                (M::Nt, 10.0),
                (M::Mrv, 10.0),
                (M::Mlv, 10.0),
            ],
        ),
        // The right wing lies toward −x: out is down its range.
        (38, "nostril dilator", &[(M::Nrh, -45.0), (M::Nlh, 45.0)]),
        (39, "nostril compressor", &[(M::Nrh, 35.0), (M::Nlh, -35.0)]),
    ]
};

/// Ear action descriptors for a face with ears, numbered as CatFACS and
/// EquiFACS number them (EAD 101...). The right ear lies toward −x.
const EARS: [UnitRow; 4] = {
    use Motor as M;
    [
        (
            101,
            "ears forward (pricked)",
            &[
                (M::Earv, 35.0),
                (M::Ealv, 35.0),
                (M::Earh, 15.0),
                (M::Ealh, -15.0),
            ],
        ),
        (
            103,
            "ear flattener (laid back)",
            &[
                (M::Earv, -55.0),
                (M::Ealv, -55.0),
                (M::Earh, -45.0),
                (M::Ealh, 45.0),
            ],
        ),
        (
            104,
            "ear rotator (tips out)",
            &[(M::Earh, -50.0), (M::Ealh, 50.0)],
        ),
        (
            105,
            "ears downward (drooped)",
            &[
                (M::Earv, -75.0),
                (M::Ealv, -75.0),
                (M::Earh, -20.0),
                (M::Ealh, 20.0),
            ],
        ),
    ]
};

/// What a face with ears adds to the prototypes: anger and fear lay the
/// ears back.
const EAR_EXPRESSIONS: [(&str, &str); 2] = [("angry", "+103D"), ("afraid", "+103")];

impl Facs {
    /// The defaults from the coding scheme (see the module docs), for a
    /// face with the paper's features only.
    pub fn scheme() -> Facs {
        Facs::scheme_for(Parts::default())
    }

    /// The defaults for a face with these parts: with a nose, AU 9 and 10
    /// move it (the fallbacks are for faces without) and AU 38 and 39 are
    /// there; with ears, the ear descriptors, and anger and fear lay them
    /// back.
    pub fn scheme_for(parts: Parts) -> Facs {
        let mut table = SCHEME.to_vec();
        let mut add = |rows: &[UnitRow]| {
            for row in rows {
                table.retain(|r| r.0 != row.0);
                table.push(*row);
            }
        };
        if parts.nose {
            add(&NOSE);
        }
        if parts.ears {
            add(&EARS);
        }
        let units = table
            .into_iter()
            .map(|(number, name, offsets)| {
                let unit = ActionUnit {
                    number,
                    name: name.to_string(),
                    offsets: offsets.to_vec(),
                };
                (number, unit)
            })
            .collect();
        let expressions = EXPRESSIONS
            .iter()
            .map(|(name, aus, _)| {
                let more = EAR_EXPRESSIONS
                    .iter()
                    .find(|e| parts.ears && e.0 == *name)
                    .map_or("", |e| e.1);
                let c = Combination::parse(&format!("{aus}{more}")).expect("the defaults parse");
                (name.to_string(), c)
            })
            .collect();
        Facs { units, expressions }
    }

    /// This table for a face whose parts change from `from` to `to`: what
    /// is still the old parts' default becomes the new parts' default (AU
    /// 9 moves a new nose; a nose taken away gives back the fallback);
    /// what the face file changed stays.
    pub fn rebased(&self, from: Parts, to: Parts) -> Facs {
        let (old, new) = (Facs::scheme_for(from), Facs::scheme_for(to));
        let mut out = new.clone();
        for (n, u) in &self.units {
            if old.units.get(n) != Some(u) {
                out.units.insert(*n, u.clone());
            }
        }
        for (name, c) in &self.expressions {
            if old.expressions.get(name) != Some(c) {
                out.expressions.insert(name.clone(), c.clone());
            }
        }
        out
    }

    /// The expression called `name` (or one of its other names).
    pub fn expression(&self, name: &str) -> Option<(&str, &Combination)> {
        let name = EXPRESSIONS
            .iter()
            .find(|(_, _, aliases)| aliases.contains(&name))
            .map_or(name, |e| e.0);
        self.expressions
            .get_key_value(name)
            .map(|(k, c)| (k.as_str(), c))
    }

    /// The offsets of `c` at full intensity, added up per motor; the first
    /// unit the face does not know, if any, is the error.
    pub fn offsets(&self, c: &Combination) -> Result<Vec<(Motor, f32)>, u8> {
        let mut sum = [0.0f32; Motor::COUNT];
        for t in &c.0 {
            let unit = self.units.get(&t.unit).ok_or(t.unit)?;
            for &(m, v) in &unit.offsets {
                let applies = match (t.side, side_of(m)) {
                    (Side::Both, _) => true,
                    (side, Some(s)) => side == s,
                    // One-sided: the mouth's bottom and the head move half.
                    (_, None) => {
                        sum[m.index()] += v * t.intensity * 0.5;
                        continue;
                    }
                };
                if applies {
                    sum[m.index()] += v * t.intensity;
                }
            }
        }
        Ok(Motor::ALL
            .iter()
            .filter(|m| sum[m.index()] != 0.0)
            .map(|&m| (m, sum[m.index()]))
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combinations_parse_with_sides_and_intensities() {
        let c = Combination::parse("1+2B+R12+L6C").unwrap();
        assert_eq!(c.0.len(), 4);
        assert_eq!(c.0[1].intensity, 0.4);
        assert_eq!((c.0[2].side, c.0[2].unit), (Side::Right, 12));
        assert_eq!(c.to_string(), "1+2B+R12+L6C");
        for bad in ["", "x", "12F", "1++2", "R"] {
            assert!(Combination::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_scheme_has_every_unit_the_issue_names_and_the_prototypes() {
        let f = Facs::scheme();
        for au in [
            1, 2, 4, 5, 6, 7, 12, 15, 20, 25, 26, 27, 43, 45, 46, 51, 52, 53, 54, 61, 62, 63, 64,
        ] {
            assert!(f.units.contains_key(&au), "AU {au}");
        }
        for (name, _, aliases) in EXPRESSIONS {
            let (_, c) = f.expression(name).expect(name);
            assert!(f.offsets(c).is_ok(), "{name}: every unit is known");
            for a in aliases {
                assert_eq!(f.expression(a).map(|e| e.0), Some(name));
            }
        }
    }

    #[test]
    fn offsets_add_and_one_side_stays_on_its_side() {
        let f = Facs::scheme();
        let happy = f.offsets(&Combination::parse("6+12").unwrap()).unwrap();
        let get = |o: &[(Motor, f32)], m| o.iter().find(|x| x.0 == m).map_or(0.0, |x| x.1);
        assert_eq!(get(&happy, Motor::Mrv), 40.0);
        assert_eq!(get(&happy, Motor::Erl), 25.0);
        // 1 and 4 share the medial brows: they add.
        let sad = f.offsets(&Combination::parse("1+4").unwrap()).unwrap();
        assert_eq!(get(&sad, Motor::Brm), 5.0);
        let smirk = f.offsets(&Combination::parse("R12").unwrap()).unwrap();
        assert_eq!(get(&smirk, Motor::Mrv), 40.0);
        assert_eq!(get(&smirk, Motor::Mlv), 0.0);
        assert_eq!(f.offsets(&Combination::parse("99").unwrap()), Err(99));
    }

    #[test]
    fn a_nose_and_ears_change_only_what_they_move() {
        let plain = Facs::scheme();
        let both = Facs::scheme_for(Parts {
            nose: true,
            ears: true,
        });
        let get = |f: &Facs, c: &str, m: Motor| {
            let o = f.offsets(&Combination::parse(c).unwrap()).unwrap();
            o.iter().find(|x| x.0 == m).map_or(0.0, |x| x.1)
        };
        // AU 9 wrinkles the nose where there is one; the fallback keeps the
        // brows and lids without.
        assert!(get(&both, "9", Motor::Nt) > 0.0 && get(&both, "9", Motor::Nrv) > 0.0);
        assert_eq!(get(&plain, "9", Motor::Nt), 0.0);
        assert_eq!(get(&plain, "9", Motor::Brm), -25.0);
        assert!(get(&both, "10", Motor::Nrv) > 0.0);
        assert!(plain.offsets(&Combination::parse("38").unwrap()).is_err());
        // Anger lays the ears back (both tips down and out), only with ears.
        let angry = &both.expressions["angry"];
        assert!(get(&both, &angry.to_string(), Motor::Earv) < 0.0);
        assert!(get(&both, &angry.to_string(), Motor::Earh) < 0.0);
        assert!(get(&both, &angry.to_string(), Motor::Ealh) > 0.0);
        assert_eq!(plain.expressions["angry"].to_string(), "4+5+7+23");
        // Everything else is the same table.
        for (n, u) in &plain.units {
            if ![9, 10].contains(n) {
                assert_eq!(both.units.get(n), Some(u), "AU {n}");
            }
        }
    }
}
