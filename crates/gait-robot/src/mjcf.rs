//! A light reading of an MJCF file: joint names, types and ranges, site and actuator
//! names. Enough to check a robot's TOML against its model without the physics engine
//! (the engine itself reads the whole file in `gait-sim`).

use std::path::Path;

use quick_xml::events::{BytesStart, Event};

use crate::RobotError;

/// One `<joint>` of an MJCF model.
#[derive(Debug, Clone, PartialEq)]
pub struct MjcfJoint {
    /// The `name` attribute.
    pub name: String,
    /// The `type` attribute (`hinge` when absent).
    pub kind: String,
    /// The `range` attribute in radians, if given.
    pub range: Option<[f64; 2]>,
    /// The `axis` attribute, if given (MJCF's default is `0 0 1`; a class default is
    /// not followed by this light reading).
    pub axis: Option<[f64; 3]>,
}

/// What a light reading of an MJCF file found (see `RobotModel::load`).
#[derive(Debug, Clone, Default)]
pub struct MjcfSummary {
    /// Named joints in document order (the free joint included).
    pub joints: Vec<MjcfJoint>,
    /// Site names in document order.
    pub sites: Vec<String>,
    /// `(actuator name, joint)` in document order.
    pub actuators: Vec<(String, String)>,
}

impl MjcfSummary {
    /// The joint of that name.
    pub fn joint(&self, name: &str) -> Option<&MjcfJoint> {
        self.joints.iter().find(|j| j.name == name)
    }
}

fn attr(e: &BytesStart<'_>, key: &str, path: &Path) -> Result<Option<String>, RobotError> {
    for a in e.attributes() {
        let a = a.map_err(|err| RobotError::Mjcf {
            path: path.to_owned(),
            message: err.to_string(),
        })?;
        if a.key.as_ref() == key {
            let v = a
                .normalized_value(quick_xml::XmlVersion::Implicit1_0)
                .map_err(|err| RobotError::Mjcf {
                    path: path.to_owned(),
                    message: err.to_string(),
                })?;
            return Ok(Some(v.into_owned()));
        }
    }
    Ok(None)
}

/// Reads the joints, sites and actuators of an MJCF file.
pub fn read_mjcf(path: &Path) -> Result<MjcfSummary, RobotError> {
    let text = std::fs::read_to_string(path).map_err(|source| RobotError::Io {
        path: path.to_owned(),
        source,
    })?;
    parse_mjcf(&text, path)
}

/// Parses MJCF text; `path` only names the file in errors.
pub fn parse_mjcf(text: &str, path: &Path) -> Result<MjcfSummary, RobotError> {
    let mut reader = quick_xml::Reader::from_str(text);
    let mut out = MjcfSummary::default();
    let mut degrees = true; // MJCF's default angle unit
    let mut depth_in_default = 0usize;
    let mut saw_root = false;
    loop {
        let event = reader.read_event().map_err(|err| RobotError::Mjcf {
            path: path.to_owned(),
            message: format!("at byte {}: {err}", reader.error_position()),
        })?;
        let (e, is_start) = match &event {
            Event::Start(e) => (e.clone(), true),
            Event::Empty(e) => (e.clone(), false),
            Event::End(e) => {
                if e.name().as_ref() == "default" {
                    depth_in_default = depth_in_default.saturating_sub(1);
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let tag = e.name().as_ref().to_owned();
        if !saw_root {
            if tag != "mujoco" {
                return Err(RobotError::Mjcf {
                    path: path.to_owned(),
                    message: format!("root element is <{tag}>, expected <mujoco>"),
                });
            }
            saw_root = true;
        }
        if tag == "default" && is_start {
            depth_in_default += 1;
            continue;
        }
        if depth_in_default > 0 {
            continue; // defaults describe classes, not elements
        }
        match tag.as_str() {
            "compiler" => {
                if let Some(a) = attr(&e, "angle", path)? {
                    degrees = a != "radian";
                }
            }
            "joint" | "freejoint" => {
                let Some(name) = attr(&e, "name", path)? else {
                    continue;
                };
                let kind = if tag == "freejoint" {
                    "free".to_owned()
                } else {
                    attr(&e, "type", path)?.unwrap_or_else(|| "hinge".to_owned())
                };
                let range = match attr(&e, "range", path)? {
                    None => None,
                    Some(r) => Some(parse_range(&r, degrees).ok_or_else(|| RobotError::Mjcf {
                        path: path.to_owned(),
                        message: format!("<joint name=\"{name}\"> has range=\"{r}\", expected two numbers, lower <= upper"),
                    })?),
                };
                let axis = match attr(&e, "axis", path)? {
                    None => None,
                    Some(a) => Some(parse_axis(&a).ok_or_else(|| RobotError::Mjcf {
                        path: path.to_owned(),
                        message: format!("<joint name=\"{name}\"> has axis=\"{a}\", expected three numbers, not all zero"),
                    })?),
                };
                out.joints.push(MjcfJoint {
                    name,
                    kind,
                    range,
                    axis,
                });
            }
            "site" => {
                if let Some(name) = attr(&e, "name", path)? {
                    out.sites.push(name);
                }
            }
            "position" | "motor" | "general" | "velocity" | "intvelocity" => {
                if let (Some(name), Some(joint)) =
                    (attr(&e, "name", path)?, attr(&e, "joint", path)?)
                {
                    out.actuators.push((name, joint));
                }
            }
            _ => {}
        }
    }
    if !saw_root {
        return Err(RobotError::Mjcf {
            path: path.to_owned(),
            message: "no <mujoco> element".to_owned(),
        });
    }
    Ok(out)
}

/// Three numbers, normalised to unit length (MJCF normalises a joint's axis too).
fn parse_axis(text: &str) -> Option<[f64; 3]> {
    let v: Vec<f64> = text
        .split_whitespace()
        .map(str::parse)
        .collect::<Result<_, _>>()
        .ok()?;
    let [x, y, z] = v.as_slice() else {
        return None;
    };
    let n = (x * x + y * y + z * z).sqrt();
    (n > 1e-9 && n.is_finite()).then(|| [x / n, y / n, z / n])
}

fn parse_range(text: &str, degrees: bool) -> Option<[f64; 2]> {
    let v: Vec<f64> = text
        .split_whitespace()
        .map(str::parse)
        .collect::<Result<_, _>>()
        .ok()?;
    let scale = if degrees {
        std::f64::consts::PI / 180.0
    } else {
        1.0
    };
    match v.as_slice() {
        [lo, hi] if lo <= hi => Some([lo * scale, hi * scale]),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_joints_and_skips_defaults() {
        let text = r#"<mujoco><compiler angle="degree"/>
            <default><joint range="-1 1"/></default>
            <worldbody><body><joint name="a" range="-90 90"/><site name="s"/></body></worldbody>
            <actuator><position name="pa" joint="a"/></actuator></mujoco>"#;
        let s = parse_mjcf(text, Path::new("t.xml")).unwrap();
        assert_eq!(s.joints.len(), 1);
        let r = s.joint("a").unwrap().range.unwrap();
        assert!((r[1] - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert_eq!(s.sites, vec!["s"]);
        assert_eq!(s.actuators, vec![("pa".to_owned(), "a".to_owned())]);
    }

    #[test]
    fn reads_a_joint_axis_normalised() {
        let text = r#"<mujoco><worldbody><body><joint name="a" axis="0 2 0"/><joint name="b"/></body></worldbody></mujoco>"#;
        let s = parse_mjcf(text, Path::new("t.xml")).unwrap();
        assert_eq!(s.joint("a").unwrap().axis, Some([0.0, 1.0, 0.0]));
        assert_eq!(s.joint("b").unwrap().axis, None);
        let bad = r#"<mujoco><worldbody><body><joint name="c" axis="0 0 0"/></body></worldbody></mujoco>"#;
        let err = parse_mjcf(bad, Path::new("t.xml")).unwrap_err().to_string();
        assert!(err.contains("\"c\"") && err.contains("0 0 0"), "{err}");
    }

    #[test]
    fn malformed_range_names_the_joint() {
        let text = r#"<mujoco><worldbody><body><joint name="knee" range="1 x"/></body></worldbody></mujoco>"#;
        let err = parse_mjcf(text, Path::new("bad.xml"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("bad.xml") && err.contains("knee") && err.contains("1 x"),
            "{err}"
        );
    }

    #[test]
    fn broken_xml_is_an_error_with_the_file() {
        let err = parse_mjcf("<mujoco><worldbody></mujoco>", Path::new("broken.xml"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("broken.xml"), "{err}");
    }
}
