//! `report.html`: the report as one self-contained page beside `report.md`. The
//! Markdown report is its text (rendered by pulldown-cmark, its learning curves put
//! inline), and figures drawn from the run's summaries with plotters: the soles with
//! their target regions and the ZMP each learned pose reached (the paper's figures 5
//! and 6), and bar charts of Tables 3 and 4 beside the paper's values and NAOqi's.
//! The replays stay pages of their own, linked.

use std::fmt::Write as _;
use std::path::Path;

use gait_robot::Side;
use plotters::prelude::*;
use pulldown_cmark::{Event, Options, Parser, Tag, TagEnd};

use crate::eval::baseline::ModeSummary;
use crate::levels::poses::PosesSummary;
use crate::levels::walk_run::WalkSummary;
use crate::runner::error::{Result, RunError};
use crate::runner::rundir::read_summary;

/// The page's file name in a run directory.
pub const REPORT_HTML_FILE: &str = "report.html";

/// Writes both reports of run directory `dir`, `report.md` and `report.html`
/// (each atomically), and returns the Markdown.
pub fn write_reports(dir: &Path) -> Result<String> {
    let md = crate::report::markdown::render(dir)?;
    let html = render_html(dir, &md)?;
    crate::runner::rundir::write_atomic(
        &dir.join(crate::report::markdown::REPORT_FILE),
        md.as_bytes(),
    )?;
    crate::runner::rundir::write_atomic(&dir.join(REPORT_HTML_FILE), html.as_bytes())?;
    Ok(md)
}

/// `gaitlab report DIR`: writes both reports of the `reproduce` run directory `dir`
/// under its run lock, and returns the Markdown. A directory that is not such a run
/// (none of [`crate::report::markdown::SECTION_FILES`] in it: an empty or a foreign one) or
/// that another process holds is refused, and nothing is written.
pub fn write_run_reports(dir: &Path) -> Result<String> {
    let sections = crate::report::markdown::SECTION_FILES;
    if !dir.is_dir() || !sections.iter().any(|f| dir.join(f).is_file()) {
        return Err(RunError::NotAReproduceRun {
            dir: dir.to_owned(),
            sections: sections.join(", "),
        });
    }
    let _lock = crate::runner::rundir::lock_run_dir(dir)?;
    write_reports(dir)
}

/// The report of run directory `dir` as a page, from its Markdown report `md`.
pub fn render_html(dir: &Path, md: &str) -> Result<String> {
    let body = markdown_html(dir, md);
    let (figures, css) = figures(dir)?;
    // The figures go before the learning curves, after the tables they draw.
    let body = match body.find("<h2>Learning curves</h2>") {
        Some(at) => format!("{}{figures}{}", &body[..at], &body[at..]),
        None => format!("{body}{figures}"),
    };
    let (head, tail) = PAGE.split_once("{{BODY}}").expect("the page has a body");
    Ok(format!(
        "{}{body}{tail}",
        head.replacen("{{STYLE}}", &css, 1)
    ))
}

/// Markdown to HTML, each image of an SVG file in `dir` put inline.
fn markdown_html(dir: &Path, md: &str) -> String {
    let mut skipping = false;
    let events = Parser::new_ext(md, Options::ENABLE_TABLES).filter_map(|e| {
        if skipping {
            // The image's alt text, up to its end.
            skipping = !matches!(e, Event::End(TagEnd::Image));
            return None;
        }
        if let Event::Start(Tag::Image { dest_url, .. }) = &e
            && let Some(svg) = inline_svg(&dir.join(dest_url.as_ref()))
        {
            skipping = true;
            return Some(Event::Html(format!("<figure>{svg}</figure>").into()));
        }
        Some(e)
    });
    let mut html = String::new();
    pulldown_cmark::html::push_html(&mut html, events);
    html
}

/// An SVG file's `<svg>` element, if it is one.
fn inline_svg(path: &Path) -> Option<String> {
    if path.extension().is_none_or(|e| e != "svg") {
        return None;
    }
    let text = std::fs::read_to_string(path).ok()?;
    text.find("<svg").map(|at| text[at..].to_owned())
}

/// The figures of what the run directory holds (none for what it lacks), and the
/// style rules that hold their pictures.
fn figures(dir: &Path) -> Result<(String, String)> {
    let mut html = String::new();
    let mut css = String::new();
    let poses: Option<PosesSummary> = read_summary(&dir.join("poses/summary.json")).ok();
    let walk: Option<WalkSummary> = read_summary(&dir.join("walk/summary.json")).ok();
    let modes: Option<Vec<ModeSummary>> = read_summary(&dir.join("baseline/summary.json")).ok();
    if poses.is_none() && walk.is_none() && modes.is_none() {
        return Ok((html, css));
    }
    html.push_str("<h2>Figures</h2>\n");
    let spread: Option<crate::eval::robust_poses::RobustVerify> = read_summary(
        &dir.join("poses")
            .join(crate::eval::robust_poses::ROBUST_VERIFY_FILE),
    )
    .ok();
    if let Some(p) = &poses {
        let spread_text = spread.as_ref().map_or(String::new(), |v| {
            let c = &v.check;
            format!(
                " Small dots: the ZMP of each randomised verify trial that stood (a step \
                 command held {} s, servo stiffness drawn within ±{} %, sensor noise), averaged \
                 over its last {} s.",
                c.hold_s, c.stiffness_pct, c.judge_s
            )
        });
        let _ = writeln!(
            html,
            "<h3>The target regions on the soles and the ZMP each pose reached (the paper's figures 5-6)</h3>\n\
             <p>Each sole from above in the paper's ZMP frame: x across the foot (the robot's right \
             positive), y along it (front positive), centimetres from the centre of the force \
             sensors' rectangle. A rectangle is a pose's target region (its number beside it; \
             the stepping poses' larger regions dashed), a dot the ZMP its pose reached at the \
             end of the kept greedy episode: filled if level 1 found the pose, hollow if not.\
             {spread_text}</p>\n<figure>{}</figure>\n{}",
            soles_svg(p, spread.as_ref())?,
            outside_frame(p)
        );
        css = pose_picture_css(dir, p);
        let _ = writeln!(
            html,
            "<h3>Every pose (the paper's figure 16)</h3>\n<p>Each pose commanded from StandInit \
             and held, seen from the side and from the front (the red cross: the centre of \
             pressure), with its number, its target region, the ZMP it reached and its leg \
             joints in degrees.</p>\n{}",
            pose_cards(p)
        );
        if let Some(w) = &walk {
            let cycles: Vec<crate::gaits::cycle::CycleRow> =
                read_summary(&dir.join("walk").join(crate::gaits::cycle::CYCLES_FILE))
                    .unwrap_or_default();
            let _ = writeln!(
                html,
                "<h3>The walkers as strips of poses (the paper's figure 17)</h3>\n{}",
                walker_strips(&dir.join("walk"), w, &cycles, &css)
            );
        }
    }
    let walked = ["baseline/replay-normal.html", "walk/at-0.15/replay.html"]
        .iter()
        .find_map(|page| replay_data(&dir.join(page)).map(|d| (*page, d)))
        // Replays written before they carried the feet have no ZMP to trace.
        .filter(|(_, d)| d.get("feet").is_some());
    if let Some((page, data)) = walked {
        let _ = writeln!(
            html,
            "<h3>A walk's ZMP trace</h3>\n<p>Each foot's ZMP from its force sensors over the \
             replayed trial <a href=\"{page}\">{page}</a> ({}), along and across its sole; the \
             dashed lines are the sole's edges, so a ZMP between them is inside that foot's \
             support polygon. A gap is a foot in the air.</p>\n<figure>{}</figure>",
            crate::eval::replay::html_escape(data["gait"].as_str().unwrap_or("")),
            zmp_trace_svg(&data)?
        );
    }
    if let Some(w) = &walk {
        let course = w.distance_from == Some(gait_tasks::DistanceFrom::Odometry);
        let what = if course {
            format!(
                "our walkers' speed over the {} m course (ground truth, the trials from the \
                 standing state); the paper's speeds are to 8 cm",
                w.goal_distance_m
            )
        } else {
            "our walkers' speed to 8 cm in their kept greedy episode".to_owned()
        };
        let _ = writeln!(
            html,
            "<h3>Table 3 as bars</h3>\n<p>Speed at each action time: {what}, the paper's Table 3, \
             and NAOqi's walk on the real NAO (the paper's Table 4) for scale.</p>\n<figure>{}</figure>",
            table_3_svg(w, course)?
        );
    }
    if let Some(m) = &modes {
        let _ = writeln!(
            html,
            "<h3>Table 4 as bars</h3>\n<p>Speed of each mode of our ZMP walking engine (over \
             its trials' distance) and of NAOqi's built-in walk on the real NAO (the paper's \
             Table 4, 8 cm).</p>\n<figure>{}</figure>",
            table_4_svg(m)?
        );
    }
    Ok((html, css))
}

fn draw_error(what: &str) -> impl Fn(DrawingAreaErrorKind<std::io::Error>) -> RunError + '_ {
    move |e| RunError::Draw {
        path: REPORT_HTML_FILE.into(),
        message: format!("{what}: {e}"),
    }
}

const OURS: RGBColor = RGBColor(42, 111, 219);
const PAPER: RGBColor = RGBColor(230, 140, 30);
const NAOQI: RGBColor = RGBColor(120, 120, 120);

/// The soles figure's frame, cm: x across, y along.
const SOLE_X_CM: std::ops::Range<f64> = -3.0..3.0;
const SOLE_Y_CM: std::ops::Range<f64> = -3.0..5.5;

fn in_frame(x: f64, y: f64) -> bool {
    SOLE_X_CM.contains(&x) && SOLE_Y_CM.contains(&y)
}

/// The reached ZMPs the soles figure cannot show, as a sentence (empty if none).
fn outside_frame(s: &PosesSummary) -> String {
    let out: Vec<String> = s
        .poses
        .iter()
        .filter_map(|r| {
            r.zmp_cm
                .filter(|&[x, y]| !in_frame(x, y))
                .map(|[x, y]| (r.id, x, y))
        })
        .map(|(id, x, y)| format!("pose {id} (x {x:.2}, y {y:.2} cm)"))
        .collect();
    if out.is_empty() {
        String::new()
    } else {
        format!("<p>Reached outside the frame: {}.</p>\n", out.join(", "))
    }
}

/// The two soles with the regions and reached ZMPs, and the randomised verify's
/// spread where the run has one.
fn soles_svg(
    s: &PosesSummary,
    spread: Option<&crate::eval::robust_poses::RobustVerify>,
) -> Result<String> {
    let err = draw_error("the soles figure");
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 470)).into_drawing_area();
        root.fill(&WHITE).map_err(&err)?;
        let halves = root.split_evenly((1, 2));
        for (half, side, name) in [
            (&halves[0], Side::Left, "left sole"),
            (&halves[1], Side::Right, "right sole"),
        ] {
            let mut chart = ChartBuilder::on(half)
                .caption(name, ("sans-serif", 18))
                .margin(10)
                .x_label_area_size(36)
                .y_label_area_size(40)
                .build_cartesian_2d(SOLE_X_CM, SOLE_Y_CM)
                .map_err(&err)?;
            chart
                .configure_mesh()
                .x_desc("x across, cm (right +)")
                .y_desc("y along, cm (front +)")
                .light_line_style(WHITE.mix(0.0))
                .draw()
                .map_err(&err)?;
            for row in &s.poses {
                let Some(target) = s.target(row.id).filter(|t| t.foot == side) else {
                    continue;
                };
                let r = target.region;
                let colour = Palette99::pick(row.id as usize).to_rgba();
                let corners = [(r.x_cm[0], r.y_cm[0]), (r.x_cm[1], r.y_cm[1])];
                if target.step.is_some() {
                    // A dashed outline for the stepping poses' large regions.
                    let outline = [
                        (r.x_cm[0], r.y_cm[0]),
                        (r.x_cm[1], r.y_cm[0]),
                        (r.x_cm[1], r.y_cm[1]),
                        (r.x_cm[0], r.y_cm[1]),
                        (r.x_cm[0], r.y_cm[0]),
                    ];
                    chart
                        .draw_series(DashedLineSeries::new(outline, 4, 3, colour.stroke_width(1)))
                        .map_err(&err)?;
                } else {
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            corners,
                            colour.mix(0.35).filled(),
                        )))
                        .map_err(&err)?;
                }
                chart
                    .draw_series(std::iter::once(Text::new(
                        row.id.to_string(),
                        (r.x_cm[1] + 0.05, r.y_cm[1]),
                        ("sans-serif", 12).into_font().color(&colour),
                    )))
                    .map_err(&err)?;
                let trials = spread
                    .and_then(|v| v.rows.iter().find(|r| r.id == row.id))
                    .map_or(&[][..], |r| r.zmp_cm.as_slice());
                chart
                    .draw_series(
                        trials
                            .iter()
                            .filter(|&&[x, y]| in_frame(x, y))
                            .map(|&[x, y]| Circle::new((x, y), 1, colour.mix(0.7).filled())),
                    )
                    .map_err(&err)?;
                if let Some([x, y]) = row.zmp_cm.filter(|&[x, y]| in_frame(x, y)) {
                    let style = if row.found {
                        colour.filled()
                    } else {
                        colour.stroke_width(2)
                    };
                    chart
                        .draw_series(std::iter::once(Circle::new((x, y), 4, style)))
                        .map_err(&err)?;
                }
            }
        }
        root.present().map_err(&err)?;
    }
    Ok(svg)
}

/// Grouped bars: each category's values (None: no bar), a series per colour.
fn bars_svg(
    title: &str,
    y_desc: &str,
    categories: &[String],
    series: &[(&str, RGBColor, Vec<Option<f64>>)],
) -> Result<String> {
    let err = draw_error(title);
    let top = series
        .iter()
        .flat_map(|(_, _, v)| v.iter().flatten().copied())
        .fold(1.0, f64::max)
        * 1.4; // room for the legend above the bars
    let n = categories.len() as f64;
    let width = 1.0 / (series.len() as f64 + 1.0);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 360)).into_drawing_area();
        root.fill(&WHITE).map_err(&err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(34)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..n, 0.0..top)
            .map_err(&err)?;
        let labels = categories.to_vec();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .light_line_style(WHITE.mix(0.0))
            .x_labels(categories.len() * 2 + 1)
            .x_label_formatter(&move |x| {
                // A label at each category's centre.
                let k = (x - 0.5).round();
                if (x - 0.5 - k).abs() < 1e-6 && k >= 0.0 {
                    labels.get(k as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .y_desc(y_desc)
            .draw()
            .map_err(&err)?;
        for (j, (name, colour, values)) in series.iter().enumerate() {
            let colour = *colour;
            let bars = values.iter().enumerate().filter_map(|(k, v)| {
                let x = k as f64 + width * (j as f64 + 0.5);
                v.map(|v| Rectangle::new([(x, 0.0), (x + width, v)], colour.filled()))
            });
            chart
                .draw_series(bars)
                .map_err(&err)?
                .label(*name)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 12, y + 5)], colour.filled())
                });
            let values_text = values.iter().enumerate().filter_map(|(k, v)| {
                let x = k as f64 + width * (j as f64 + 0.5);
                v.map(|v| {
                    Text::new(
                        format!("{v:.2}"),
                        (x, v + top * 0.04),
                        ("sans-serif", 11).into_font(),
                    )
                })
            });
            chart.draw_series(values_text).map_err(&err)?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(&err)?;
        root.present().map_err(&err)?;
    }
    Ok(svg)
}

/// NAOqi's speeds (the paper's Table 4), cm/s.
fn naoqi(mode: &str) -> Option<f64> {
    crate::eval::paper::table_4(mode).map(|r| r.speed_cm_s)
}

fn table_3_svg(w: &WalkSummary, course: bool) -> Result<String> {
    let mut categories: Vec<String> = w
        .walkers
        .iter()
        .map(|r| format!("{:.2} s", r.action_time_s))
        .collect();
    let ours: Vec<Option<f64>> = w
        .walkers
        .iter()
        .map(|r| {
            if course {
                r.trial_goal_speed_cm_s
            } else {
                r.speed_cm_s
            }
        })
        .collect();
    let mut paper: Vec<Option<f64>> = w
        .walkers
        .iter()
        .map(|r| crate::eval::paper::table_3(r.action_time_s).map(|p| p.speed_cm_s))
        .collect();
    let mut ours = ours;
    let mut naoqi_bars = vec![None; categories.len()];
    for mode in ["normal", "fast"] {
        categories.push(format!("NAOqi {mode}"));
        ours.push(None);
        paper.push(None);
        naoqi_bars.push(naoqi(mode));
    }
    bars_svg(
        "Table 3: speed of the learned walks",
        "cm/s",
        &categories,
        &[
            ("ours", OURS, ours),
            ("paper", PAPER, paper),
            ("NAOqi (paper's Table 4)", NAOQI, naoqi_bars),
        ],
    )
}

fn table_4_svg(modes: &[ModeSummary]) -> Result<String> {
    let categories: Vec<String> = modes.iter().map(|m| m.mode.clone()).collect();
    bars_svg(
        "Table 4: the ZMP walking engine and NAOqi's walk",
        "cm/s",
        &categories,
        &[
            (
                "ours (ZMP engine)",
                OURS,
                modes.iter().map(|m| m.speed_cm_s).collect(),
            ),
            (
                "NAOqi (paper's Table 4)",
                NAOQI,
                modes.iter().map(|m| naoqi(&m.mode)).collect(),
            ),
        ],
    )
}

/// The pictures of the poses (`poses/pose-NN.png`, side and front) as CSS classes
/// `pose-NN`, each picture once: the cards and the strips refer to them.
fn pose_picture_css(dir: &Path, s: &PosesSummary) -> String {
    use base64::Engine as _;
    let mut css = String::new();
    for row in &s.poses {
        let file = dir.join(format!("poses/pose-{:02}.png", row.id));
        if let Ok(bytes) = std::fs::read(&file) {
            let data = base64::engine::general_purpose::STANDARD.encode(bytes);
            let _ = writeln!(
                css,
                ".pose-{:02} {{ background-image: url(data:image/png;base64,{data}); }}",
                row.id
            );
        }
    }
    css
}

/// The leg joints of a pose (hips, knees, ankles), degrees, as one line.
fn leg_joints(row: &crate::levels::poses::PoseRow) -> String {
    row.joint_deg
        .iter()
        .filter(|(name, _)| {
            let n = name.to_ascii_lowercase();
            ["hip", "knee", "ankle"].iter().any(|k| n.contains(k))
        })
        .map(|(name, deg)| format!("{name} {deg:.1}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The paper's figure 16 for every pose: its picture, number, target and leg joints.
fn pose_cards(s: &PosesSummary) -> String {
    let mut html = String::from("<div class=\"cards\">\n");
    for row in &s.poses {
        let target = s.target(row.id);
        let foot = target.map_or("-", |t| match t.foot {
            Side::Left => "left foot",
            Side::Right => "right foot",
        });
        let region = target.map_or(String::new(), |t| {
            let r = t.region;
            format!(
                "target x [{:+.2}, {:+.2}], y [{:+.2}, {:+.2}] cm",
                r.x_cm[0], r.x_cm[1], r.y_cm[0], r.y_cm[1]
            )
        });
        let reached = row.zmp_cm.map_or("no ZMP".to_owned(), |[x, y]| {
            format!("reached x {x:+.2}, y {y:+.2} cm")
        });
        let found = if row.found { "found" } else { "not found" };
        let _ = writeln!(
            html,
            "<figure class=\"card\"><div class=\"pic pose-{:02}\" role=\"img\" aria-label=\"pose {}\"></div>\
             <figcaption><b>Pose {}</b>, {foot}, {found}<br>{region}; {reached}<br>\
             <small>{}</small></figcaption></figure>",
            row.id,
            row.id,
            row.id,
            leg_joints(row)
        );
    }
    html.push_str("</div>\n");
    html
}

/// The most poses a walker's strip shows of its kept greedy episode.
const STRIP_POSES: usize = 16;

/// The poses of a walker's kept greedy episode, in order (its `walker_run.json`).
fn kept_sequence(walk_dir: &Path, action_time_s: f64) -> Option<Vec<u8>> {
    let file = crate::levels::walk::walker_dir(walk_dir, action_time_s)
        .join(crate::levels::walk::WALKER_FILE);
    let run: serde_json::Value = read_summary(&file).ok()?;
    run["result"]["poses_used"]
        .as_array()?
        .iter()
        .map(|v| v.as_u64().and_then(|id| u8::try_from(id).ok()))
        .collect()
}

/// The paper's figure 17 for every walker: the poses it repeats (its cycle), else its
/// kept greedy episode's poses in order, as a strip of pictures with the action time.
fn walker_strips(
    walk_dir: &Path,
    w: &WalkSummary,
    cycles: &[crate::gaits::cycle::CycleRow],
    pictures: &str,
) -> String {
    let mut html = String::new();
    for walker in &w.walkers {
        let cycle = cycles
            .iter()
            .find(|c| (c.action_time_s - walker.action_time_s).abs() < 1e-9)
            .and_then(|c| c.cycle.as_ref());
        let (ids, what): (Vec<u8>, String) = match cycle {
            Some(c) => (
                c.poses.iter().map(|p| p.id).collect(),
                format!(
                    "its cycle: {:.2} s, {:.1} cm a cycle, {:.2} cm/s",
                    c.period_s,
                    100.0 * c.stride_m,
                    c.speed_cm_s
                ),
            ),
            None => match kept_sequence(walk_dir, walker.action_time_s) {
                Some(seq) if seq.len() > STRIP_POSES => (
                    seq[..STRIP_POSES].to_vec(),
                    format!(
                        "the first {STRIP_POSES} of the {} poses of its kept greedy episode",
                        seq.len()
                    ),
                ),
                Some(seq) => (seq, "the poses of its kept greedy episode".to_owned()),
                None => (
                    walker.poses_used.clone(),
                    "the poses it uses (no cycle repeats)".to_owned(),
                ),
            },
        };
        let _ = writeln!(
            html,
            "<p><b>Walker at {:.2} s</b>: {what}</p>\n<div class=\"strip\">",
            walker.action_time_s
        );
        for id in ids {
            let class = format!("pose-{id:02}");
            let pic = if pictures.contains(&format!(".{class} ")) {
                format!("<div class=\"pic {class}\" role=\"img\" aria-label=\"pose {id}\"></div>")
            } else {
                String::new()
            };
            let _ = writeln!(
                html,
                "<figure class=\"step\">{pic}<figcaption>pose {id}, {:.2} s</figcaption></figure>",
                walker.action_time_s
            );
        }
        html.push_str("</div>\n");
    }
    html
}

/// The data of a replay page, if `path` is one.
fn replay_data(path: &Path) -> Option<serde_json::Value> {
    let page = std::fs::read_to_string(path).ok()?;
    serde_json::from_str(crate::eval::replay::page_data(&page)?).ok()
}

/// Each foot's ZMP over a replayed walk, along and across its sole (millimetres from
/// the sole's centre), between the sole's edges: the support polygon of one foot.
fn zmp_trace_svg(replay: &serde_json::Value) -> Result<String> {
    let err = draw_error("the ZMP trace");
    let frames = replay["frames"].as_array().cloned().unwrap_or_default();
    let t_end = frames
        .last()
        .and_then(|f| f["t"].as_f64())
        .unwrap_or(1.0)
        .max(0.1);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 420)).into_drawing_area();
        root.fill(&WHITE).map_err(&err)?;
        let rows = root.split_evenly((2, 1));
        for (area, axis, name) in [(&rows[0], 0, "along"), (&rows[1], 1, "across")] {
            let half = |k: usize| {
                let sole = replay["feet"][k]["sole"].as_u64().unwrap_or(0) as usize;
                replay["shapes"][sole]["size"][axis].as_f64().unwrap_or(0.0) / 10.0
            };
            let edge = half(0).max(half(1)).max(1.0) * 1.25;
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!("each foot's ZMP {name} its sole (mm from the sole's centre)"),
                    ("sans-serif", 15),
                )
                .margin(8)
                .x_label_area_size(28)
                .y_label_area_size(44)
                .build_cartesian_2d(0.0..t_end, -edge..edge)
                .map_err(&err)?;
            chart
                .configure_mesh()
                .light_line_style(WHITE.mix(0.0))
                .x_desc("s")
                .draw()
                .map_err(&err)?;
            for (k, colour) in [(0, OURS), (1, RGBColor(217, 72, 43))] {
                let centre = replay["feet"][k]["sole_xy_mm"][axis]
                    .as_f64()
                    .unwrap_or(0.0);
                let h = half(k);
                for e in [-h, h] {
                    chart
                        .draw_series(DashedLineSeries::new(
                            [(0.0, e), (t_end, e)],
                            5,
                            4,
                            colour.mix(0.6).stroke_width(1),
                        ))
                        .map_err(&err)?;
                }
                // One line per stretch of contact: a foot in the air has no ZMP.
                let mut stretch: Vec<(f64, f64)> = Vec::new();
                let mut stretches = Vec::new();
                for f in &frames {
                    match (f["t"].as_f64(), f["zmp"][k][axis].as_f64()) {
                        (Some(t), Some(z)) => stretch.push((t, z / 10.0 - centre)),
                        _ if !stretch.is_empty() => stretches.push(std::mem::take(&mut stretch)),
                        _ => {}
                    }
                }
                stretches.push(stretch);
                let label = if k == 0 { "left foot" } else { "right foot" };
                for (j, s) in stretches.into_iter().filter(|s| !s.is_empty()).enumerate() {
                    let series = chart
                        .draw_series(LineSeries::new(s, colour.stroke_width(2)))
                        .map_err(&err)?;
                    if j == 0 && axis == 0 {
                        series.label(label).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 14, y)], colour.stroke_width(2))
                        });
                    }
                }
            }
            if axis == 0 {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .position(SeriesLabelPosition::UpperRight)
                    .draw()
                    .map_err(&err)?;
            }
        }
        root.present().map_err(&err)?;
    }
    Ok(svg)
}

/// The page around the report's body.
const PAGE: &str = r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>gaitlab report</title>
<style>
  body { margin: 0 auto; max-width: 1100px; padding: 16px 24px 48px; font: 15px/1.5 system-ui, sans-serif; color: #222; background: #fbfbfa; }
  h1 { font-size: 26px; border-bottom: 2px solid #ddd; padding-bottom: 6px; }
  h2 { font-size: 21px; margin-top: 36px; border-bottom: 1px solid #e3e3e3; padding-bottom: 4px; }
  h3 { font-size: 17px; margin-top: 24px; }
  table { border-collapse: collapse; margin: 10px 0 18px; font-size: 13px; display: block; overflow-x: auto; }
  th, td { border: 1px solid #d8d8d8; padding: 4px 8px; text-align: left; vertical-align: top; }
  th { background: #eef1f5; }
  tr:nth-child(even) td { background: #f6f7f8; }
  code { background: #eef0f2; padding: 1px 4px; border-radius: 3px; font-size: 90%; }
  figure { margin: 12px 0; overflow-x: auto; }
  figure svg { max-width: 100%; height: auto; border: 1px solid #e5e5e5; background: #fff; }
  a { color: #1f5fbf; }
  .cards { display: grid; grid-template-columns: repeat(auto-fill, minmax(320px, 1fr)); gap: 12px; }
  .card { margin: 0; background: #fff; border: 1px solid #e3e3e3; padding: 6px; }
  .card figcaption { font-size: 12px; }
  .pic { width: 100%; aspect-ratio: 640 / 420; background-size: contain; background-repeat: no-repeat; }
  .strip { display: flex; gap: 4px; overflow-x: auto; margin-bottom: 14px; }
  .step { margin: 0; flex: 0 0 170px; background: #fff; border: 1px solid #e3e3e3; }
  .step figcaption { font-size: 11px; text-align: center; }
{{STYLE}}
</style>
</head>
<body>
{{BODY}}
</body>
</html>
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_becomes_html_and_an_svg_image_goes_inline() {
        let dir = std::env::temp_dir().join(format!("gaitlab-report-html-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("walk")).unwrap();
        std::fs::write(dir.join("walk/curve.svg"), "<svg width=\"1\"><rect/></svg>").unwrap();
        let md = "# Title\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n![walk](walk/curve.svg)\n\n![gone](walk/none.svg)\n";
        let page = render_html(&dir, md).unwrap();
        assert!(page.contains("<h1>Title</h1>"));
        assert!(page.contains("<td>1</td>"), "tables render");
        assert!(page.contains("<figure><svg width=\"1\"><rect/></svg></figure>"));
        assert!(
            !page.contains(">walk<"),
            "the inlined image's alt text is gone"
        );
        assert!(
            page.contains("<img src=\"walk/none.svg\""),
            "a missing file stays a link"
        );
        // No summaries: no figures.
        assert!(!page.contains("<h2>Figures</h2>"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
