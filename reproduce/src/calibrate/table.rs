//! The calibration written down: `CALIBRATION.md` (the score surface, the chosen setup, every
//! claim's outcome there and in the sensitivity rows), `scores.csv` (every candidate × claim)
//! and `setup.ron` (the chosen setup as a scenario file, what `scenarios/paper_calibrated.ron`
//! holds).

use std::fmt::Write;

use super::{
    AREAS_KM, CALIBRATION_MASTER, Calibration, Candidate, PLATEAU_REPLICATES, PLATEAU_SHARE,
    SELECTION_FINDINGS, part_score, selected, total,
};
use crate::claims::Verdict;
use crate::claims::check::Outcome;
use crate::figures::REPORT_MASTER;

/// The largest score a candidate can reach: a point a claim, one more a stated number.
pub fn max_score(c: &Calibration) -> u32 {
    c.claims
        .iter()
        .map(|k| 1 + u32::from(k.test.paper_number().is_some()))
        .sum()
}

/// The largest score on the selection set (`selection`) or the test set.
fn max_part(c: &Calibration, selection: bool) -> u32 {
    c.claims
        .iter()
        .filter(|k| selected(k) == selection)
        .map(|k| 1 + u32::from(k.test.paper_number().is_some()))
        .sum()
}

/// A candidate's two scores, as the tables print them.
fn scores(c: &Calibration, o: &[Outcome]) -> String {
    format!(
        "selection **{}**, test {}",
        part_score(&c.claims, o, true),
        part_score(&c.claims, o, false)
    )
}

/// The plateau: every candidate whose selection score reaches the chosen one's in at least
/// [`PLATEAU_SHARE`] of the seed-bootstrap replicates, with its held-out test score.
fn plateau(c: &Calibration, out: &mut String) {
    let _ = writeln!(
        out,
        "## The plateau: the candidates the choice cannot tell apart\n\n\
         The paired seeds resampled with replacement ({PLATEAU_REPLICATES} replicates, one draw for every candidate): the share \
         of replicates in which a candidate's selection score reaches the chosen one's. At {:.0} % or more it is on the plateau — \
         the selection set does not tell it from the chosen setup — and its held-out test score says what the choice among \
         them would change.\n\n| candidate | selection score | reaches the chosen's | test score |\n|---|---|---|---|",
        100.0 * PLATEAU_SHARE
    );
    let mut on: Vec<(usize, f64)> = c
        .reach
        .iter()
        .copied()
        .enumerate()
        .filter(|&(_, r)| r >= PLATEAU_SHARE)
        .collect();
    on.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    for (i, r) in on {
        let (k, o) = &c.grid[i];
        let star = if i == c.chosen { " **(chosen)**" } else { "" };
        let _ = writeln!(
            out,
            "| {}{star} | {} of {} | {:.0} % | {} of {} |",
            k.label(),
            part_score(&c.claims, o, true),
            max_part(c, true),
            100.0 * r,
            part_score(&c.claims, o, false),
            max_part(c, false)
        );
    }
    out.push('\n');
}

fn mark(o: &Outcome) -> String {
    let sign = match o.verdict {
        Verdict::Agrees => "✓",
        Verdict::Flat => "·",
        Verdict::Opposite => "✗",
        Verdict::Untestable => "–",
    };
    match o.magnitude {
        Some(true) => format!("{sign}✓"),
        Some(false) => format!("{sign}✗"),
        None => sign.to_owned(),
    }
}

fn counts(o: &[Outcome]) -> (usize, usize, usize) {
    let n = |v: Verdict| o.iter().filter(|o| o.verdict == v).count();
    let m = o.iter().filter(|o| o.magnitude == Some(true)).count();
    (n(Verdict::Agrees), n(Verdict::Opposite), m)
}

/// The score surface: areas down, the two readings of the buffer and of `B_n` across.
fn surface(c: &Calibration, out: &mut String) {
    let _ = writeln!(
        out,
        "| area | forwarded, B/N | forwarded, fixed B_n | computed, B/N | computed, fixed B_n |\n|---|---|---|---|---|"
    );
    for &area in &AREAS_KM {
        let cells: Vec<String> = [(false, false), (false, true), (true, false), (true, true)]
            .iter()
            .map(|&(b, f)| {
                c.grid
                    .iter()
                    .enumerate()
                    .find(|(_, (k, _))| {
                        k.area_km == area && k.compute_buffered == b && k.fixed_bn == f
                    })
                    .map_or(String::new(), |(i, (_, o))| {
                        let (agree, opposite, magnitude) = counts(o);
                        let star = if i == c.chosen { " **(chosen)**" } else { "" };
                        format!(
                            "{} ({agree} signs, {magnitude} numbers, {opposite} opposite){star}",
                            scores(c, o)
                        )
                    })
            })
            .collect();
        if cells.iter().all(String::is_empty) {
            continue;
        }
        let _ = writeln!(out, "| {area} km | {} |", cells.join(" | "));
    }
}

fn outcomes_table(c: &Calibration, rows: &[(&Candidate, &Vec<Outcome>)], out: &mut String) {
    let _ = write!(out, "| claim |");
    for (k, _) in rows {
        let _ = write!(out, " {} |", k.label());
    }
    let _ = write!(out, "\n|---|");
    for _ in rows {
        let _ = write!(out, "---|");
    }
    out.push('\n');
    for (i, claim) in c.claims.iter().enumerate() {
        let set = if selected(claim) { "selection" } else { "test" };
        let _ = write!(out, "| {} ({set}) |", claim.text);
        for (_, o) in rows {
            let _ = write!(out, " {} {} |", o[i].text, mark(&o[i]));
        }
        out.push('\n');
    }
    let _ = write!(out, "| **score** |");
    for (_, o) in rows {
        let _ = write!(out, " {} |", scores(c, o));
    }
    out.push('\n');
}

/// `CALIBRATION.md`.
pub fn markdown(c: &Calibration) -> String {
    let mut out = String::new();
    let chosen = &c.grid[c.chosen].0;
    let _ = writeln!(
        out,
        "# Calibration: which reading of the paper reproduces the most of section V\n\n\
         Made by `ntnsim reproduce --calibrate`. Every candidate plays every claim's worlds with MaxAge on {} paired seeds \
         (replication r on seed `derive_seed({CALIBRATION_MASTER}, r)`; the report's use master seed {REPORT_MASTER}, so the setup \
         is chosen on other seeds than it is reported on){}. A claim scores one point when its sign agrees (the paired change \
         beyond two standard errors in the paper's direction) and one more when the paper states a number and it lies inside \
         our 95 % interval (change ± 1.96 s.e.; for \"roughly halves\", the ratio of the mean AoIs within 0.5 ± 0.1). \
         The setup is **chosen on the selection set** — the claims of the findings {} (the radio findings: the area, the \
         link budget, sets their numbers directly), at most {} points — and **tested on the held-out set**, every other \
         claim (at most {} points), which the choice never sees.\n",
        c.scale.replications,
        c.scale.horizon_slots.map_or(String::new(), |h| format!(
            ", {h}-slot episodes (a quick run)"
        )),
        SELECTION_FINDINGS.map(|f| format!("`{f}`")).join(", "),
        max_part(c, true),
        max_part(c, false)
    );
    let o = &c.grid[c.chosen].1;
    let _ = writeln!(
        out,
        "**The reproduction setup: {}** (selection score {} of {}; held-out test score {} of {}; all claims {} of {}). \
         `scenarios/paper_calibrated.ron` holds it.\n",
        chosen.label(),
        part_score(&c.claims, o, true),
        max_part(c, true),
        part_score(&c.claims, o, false),
        max_part(c, false),
        total(o),
        max_score(c)
    );
    plateau(c, &mut out);
    let _ = writeln!(out, "## The score surface\n");
    surface(c, &mut out);
    let _ = writeln!(
        out,
        "\n## Every claim in the chosen setup, MODEL.md's (2 km) and the paper's text (200 km)\n\n\
         ✓ the sign agrees, · flat (within two s.e.), ✗ opposite; a second mark: the paper's number inside our interval (✓) or not (✗).\n"
    );
    let pick = |area: f64| {
        c.grid
            .iter()
            .find(|(k, _)| k.area_km == area && !k.compute_buffered && !k.fixed_bn)
    };
    let mut rows: Vec<(&Candidate, &Vec<Outcome>)> =
        vec![(&c.grid[c.chosen].0, &c.grid[c.chosen].1)];
    for area in [2.0, 200.0] {
        if let Some((k, o)) = pick(area)
            && k != chosen
        {
            rows.push((k, o));
        }
    }
    outcomes_table(c, &rows, &mut out);
    let _ = writeln!(
        out,
        "\n## Sensitivity: the chosen setup with one choice changed (the grid's neighbours, then the choices the grid keeps fixed)\n"
    );
    let mut rows: Vec<(&Candidate, &Vec<Outcome>)> =
        vec![(&c.grid[c.chosen].0, &c.grid[c.chosen].1)];
    rows.extend(neighbours(c));
    rows.extend(c.variations.iter().map(|(k, o)| (k, o)));
    for chunk in rows[1..].chunks(5) {
        let mut part = vec![rows[0]];
        part.extend_from_slice(chunk);
        outcomes_table(c, &part, &mut out);
        out.push('\n');
    }
    out
}

/// The grid's candidates one choice away from the chosen one: the other buffer rule, the other
/// `B_n` rule, the next smaller and larger area.
fn neighbours(c: &Calibration) -> Vec<(&Candidate, &Vec<Outcome>)> {
    let k = &c.grid[c.chosen].0;
    let i = AREAS_KM.iter().position(|&a| a == k.area_km).unwrap_or(0);
    let areas: Vec<f64> = [i.checked_sub(1), Some(i + 1)]
        .into_iter()
        .flatten()
        .filter_map(|j| AREAS_KM.get(j).copied())
        .collect();
    c.grid
        .iter()
        .filter(|(g, _)| {
            let same_rules = g.compute_buffered == k.compute_buffered && g.fixed_bn == k.fixed_bn;
            let one_rule = g.area_km == k.area_km
                && (g.compute_buffered != k.compute_buffered) != (g.fixed_bn != k.fixed_bn);
            (same_rules && areas.contains(&g.area_km)) || one_rule
        })
        .map(|(g, o)| (g, o))
        .collect()
}

/// `scores.csv`: one row a candidate and claim.
pub fn csv(c: &Calibration) -> String {
    let mut out = String::from(
        "candidate,area_km,compute_buffered,fixed_bn,extra,chosen,claim,set,value,sign,magnitude,score\n",
    );
    let all = c
        .grid
        .iter()
        .enumerate()
        .map(|(i, (k, o))| (k, o, i == c.chosen))
        .chain(c.variations.iter().map(|(k, o)| (k, o, false)));
    for (k, o, chosen) in all {
        for (claim, o) in c.claims.iter().zip(o) {
            let _ = writeln!(
                out,
                "\"{}\",{},{},{},\"{}\",{chosen},{},{},\"{}\",{},{},{}",
                k.label(),
                k.area_km,
                k.compute_buffered,
                k.fixed_bn,
                k.extra.as_ref().map_or("", |e| e.2),
                claim.id,
                if selected(claim) { "selection" } else { "test" },
                o.text,
                o.verdict.word(),
                o.magnitude
                    .map_or("", |m| if m { "agrees" } else { "differs" }),
                o.score()
            );
        }
    }
    out
}

/// The chosen setup as a scenario file: the paper scenario with the candidate's settings.
pub fn setup_ron(c: &Calibration) -> String {
    let k = &c.grid[c.chosen].0;
    let side = k.area_km * 1000.0;
    let bn = if k.fixed_bn {
        format!(
            "\n        radio: (subchannel_bandwidth: Fixed({:.1})),",
            super::FIXED_BN_HZ
        )
    } else {
        String::new()
    };
    format!(
        "// The reproduction setup `ntnsim reproduce --calibrate` chose ({}): the paper scenario\n\
         // (`paper.ron`) with the settings that reproduce the most of the paper's section V\n\
         // (docs/calibration/CALIBRATION.md has the score surface).\n\
         (\n    name: \"paper_calibrated\",\n    description: \"The paper's scenario in the calibrated reproduction setup\",\n    seed: 1,\n    world: (\n        horizon_slots: 200,\n        area: (width_m: {side:.1}, height_m: {side:.1}),\n        hap: (position_m: ({:.1}, {:.1}, 20000.0)),\n        uavs: (count: 2, compute_buffered: {}),\n        users: (count: 40),{bn}\n    ),\n    policy: MaxAge,\n)\n",
        k.label(),
        side / 2.0,
        side / 2.0,
        k.compute_buffered
    )
}
