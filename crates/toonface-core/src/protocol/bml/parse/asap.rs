//! AsapRealizer's BMLA extensions: the sequencing attributes of `<bml>`
//! and the `interrupt`, `activate` and `parametervaluechange` behaviours.

use super::super::tree::Element;
use super::super::{BMLA, Change, Sequencing, What};
use super::{Refusal, cannot};

/// The BMLA attributes of `<bml>`.
pub(super) const BMLA_BLOCK: [&str; 7] = [
    "appendAfter",
    "chunkAfter",
    "prependBefore",
    "chunkBefore",
    "onStart",
    "interrupt",
    "preplan",
];

/// A block's BMLA attributes.
pub(super) fn sequencing(root: &Element) -> Sequencing {
    let ids = |name| root.attr_in(BMLA, name).map(id_list).unwrap_or_default();
    Sequencing {
        append_after: ids("appendAfter"),
        chunk_after: ids("chunkAfter"),
        prepend_before: ids("prependBefore"),
        chunk_before: ids("chunkBefore"),
        on_start: ids("onStart"),
        interrupt: ids("interrupt"),
        preplan: root
            .attr_in(BMLA, "preplan")
            .is_some_and(|v| v.trim().eq_ignore_ascii_case("true")),
    }
}

/// `a, b,c` as ids, blanks left out.
fn id_list(s: &str) -> Vec<String> {
    s.split(',')
        .map(str::trim)
        .filter(|x| !x.is_empty())
        .map(str::to_string)
        .collect()
}

/// The composition `APPEND-AFTER(a,b)`: Some(its ids), Some(Err) when it
/// is written wrong, None when it is another composition.
pub(super) fn append_after(c: &str) -> Option<Result<Vec<String>, ()>> {
    let head = "APPEND-AFTER";
    if c.len() < head.len() || !c[..head.len()].eq_ignore_ascii_case(head) {
        return None;
    }
    let rest = c[head.len()..].trim();
    let inner = rest.strip_prefix('(').and_then(|r| r.strip_suffix(')'));
    Some(match inner.map(id_list) {
        Some(ids) if !ids.is_empty() => Ok(ids),
        _ => Err(()),
    })
}

/// One of AsapRealizer's BMLA behaviours.
pub(super) fn asap(e: &Element) -> Result<What, Refusal> {
    let target = e
        .attr("target")
        .map(str::trim)
        .filter(|t| !t.is_empty())
        .ok_or_else(|| cannot(format!("<bmla:{}> needs a target", e.name)))?
        .to_string();
    let ids = |name| e.attr(name).map(id_list).unwrap_or_default();
    Ok(match e.name.as_str() {
        "interrupt" => What::Interrupt {
            target,
            include: ids("include"),
            exclude: ids("exclude"),
        },
        "activate" => What::Activate { target },
        _ => change(e, &target)?,
    })
}

/// `<bmla:parametervaluechange target="bml1:beh1" paramId="amount">` with
/// its `<bmla:trajectory initialValue targetValue>`.
fn change(e: &Element, target: &str) -> Result<What, Refusal> {
    let Some((block, behaviour)) = target.split_once(':') else {
        return Err(cannot(format!(
            "target {target:?}: a parametervaluechange targets a behaviour as block:behaviour"
        )));
    };
    let param = e.attr("paramId").unwrap_or("").trim();
    let trajectory = e.elements().find(|c| c.name == "trajectory");
    let value = |name| trajectory.and_then(|t| t.attr(name)).map(str::trim);
    if let Some(t) = value("type").filter(|t| *t != "linear") {
        return Err(cannot(format!(
            "trajectory type {t:?}: the trajectories taken are linear"
        )));
    }
    let Some(target_value) = value("targetValue") else {
        return Err(cannot(
            "a parametervaluechange needs <bmla:trajectory targetValue=..>".into(),
        ));
    };
    let number = |v: &str| match v.parse::<f32>() {
        Ok(x) if (0.0..=1.0).contains(&x) => Ok(x),
        _ => Err(cannot(format!("amount {v:?} is not a number from 0 to 1"))),
    };
    let to = match param {
        "amount" => Change::Amount {
            initial: value("initialValue").map(number).transpose()?,
            value: number(target_value)?,
        },
        "target" => Change::Target(target_value.to_string()),
        p => {
            return Err(cannot(format!(
                "paramId {p:?}: the parameters that change are amount (face, head) and target (gaze, gazeShift, headDirectionShift); a speech's voice renders it whole before it plays, so its volume and rate cannot change while it is said"
            )));
        }
    };
    Ok(What::Change {
        block: block.to_string(),
        behaviour: behaviour.to_string(),
        to,
    })
}
