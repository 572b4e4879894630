//! What the command line prints: each command's result as the lines a person reads (`--json`
//! prints the same reports as one JSON object instead).

use std::path::Path;

use crate::bench::hold::HoldReport;
use crate::bench::noma::NomaReport;
use crate::bench::slots::SlotsReport;
use crate::bench::train::TrainBenchReport;
use crate::compare::Comparison;
use crate::run::Summary;
use crate::train::TrainReport;
use ntnsim_models::bound::AoiBound;

/// A finished run, with the folder it wrote.
pub fn run(name: &str, m: &Summary, wall_s: f64, folder: &Path, plots: bool) -> String {
    let mut out = format!(
        "{name}: {} slots with the {} policy, seed {}\n",
        m.slots, m.policy, m.seed
    );
    out += &format!("  mean slot AoI        {:.3} slots\n", m.mean_slot_aoi);
    out += &format!("  mean continuous AoI  {:.3} s\n", m.mean_continuous_aoi_s);
    out += &format!(
        "  tasks completed      {} of {}\n",
        m.tasks_completed, m.tasks_generated
    );
    out += &format!("  fingerprint          {}\n", m.fingerprint);
    out += &format!("  wall time            {wall_s:.2} s\n");
    out += &format!(
        "results in {}/ (summary.json, slots.csv, scenario.ron)\n",
        folder.display()
    );
    if plots {
        out += &format!(
            "plots in {0}/aoi.png and {0}/trajectories.png (and .svg)\n",
            folder.display()
        );
    }
    out
}

/// A finished sweep (or shard of one).
pub fn sweep(name: &str, done: usize, found: usize, wall_s: f64, out: &Path) -> String {
    let mut text = String::new();
    if found > 0 {
        text += &format!("resumed: {found} runs were already done\n");
    }
    text += &format!("{name}: {done} runs in {wall_s:.1} s\n");
    text += &format!(
        "results in {}/sweep.csv (one row per run), plot in {}/sweep.png\n",
        out.display(),
        out.display()
    );
    text
}

/// A finished training run.
pub fn train(report: &TrainReport, wall_s: f64, out: &Path) -> String {
    let r = report;
    let mut text = format!(
        "{:?}: {} episodes in {wall_s:.1} s ({:.0} steps/s)\n",
        r.algorithm, r.episodes, r.steps_per_sec
    );
    text += &format!(
        "  mean slot AoI, trained policy  {:.3}  ({}/, episode {})\n",
        r.learned_mean_slot_aoi, r.policy, r.policy_episode
    );
    text += &format!(
        "  last actors                    {:.3}\n",
        r.last_mean_slot_aoi
    );
    text += &format!(
        "  greedy                         {:.3}\n",
        r.greedy_mean_slot_aoi
    );
    text += &format!(
        "  random                         {:.3}\n",
        r.random_mean_slot_aoi
    );
    text += &format!(
        "results in {0}/ (episodes.csv, learning_curve.png, evaluation.json); policy in {0}/{1}\n",
        out.display(),
        r.policy
    );
    text
}

/// `bench hold`.
pub fn hold(r: &HoldReport) -> String {
    format!(
        "hold: {} pending, {} events x {} runs: median {:.3} s, {:.2} M events/s; BinaryHeap in the same runs {:.2} M events/s ({:.2}x) ({} CPUs, {})\n",
        r.pending,
        r.events,
        r.runs,
        r.seconds,
        r.events_per_sec / 1e6,
        r.binary_heap_events_per_sec / 1e6,
        r.speedup_over_binary_heap,
        r.machine.cpus,
        r.machine.arch,
    )
}

/// `bench noma`.
pub fn noma(r: &NomaReport) -> String {
    format!(
        "noma: {} users, {} UAVs, {} subchannels, {} links: median {:.0} ns/call, {:.0} calls/s ({} CPUs, {})\n",
        r.users,
        r.uavs,
        r.subchannels,
        r.links,
        r.ns_per_call,
        r.calls_per_sec,
        r.machine.cpus,
        r.machine.arch,
    )
}

/// `bench slots`.
pub fn slots(r: &SlotsReport) -> String {
    format!(
        "slots: {} users, {} UAVs, {} subchannels, {} policy, {} timing, {} path: median {:.0} slots/s, peak memory {} ({} CPUs, {})\n",
        r.users,
        r.uavs,
        r.subchannels,
        r.policy,
        r.timing,
        r.path,
        r.slots_per_sec,
        r.peak_rss_bytes.map_or("unknown".to_owned(), |b| format!(
            "{:.1} MiB",
            b as f64 / 1048576.0
        )),
        r.machine.cpus,
        r.machine.arch,
    )
}

/// `bench train`.
pub fn train_bench(r: &TrainBenchReport) -> String {
    format!(
        "train: batch {}, agents (obs, act) {:?}: median {:.2} ms per MADDPG update, weights {} ({} CPUs)\n",
        r.batch,
        r.obs_sizes.iter().zip(&r.act_sizes).collect::<Vec<_>>(),
        r.ms_per_update,
        r.weights_digest,
        r.machine.cpus
    )
}

/// The AoI lower bound of a scenario and what it rests on.
pub fn bound(name: &str, b: &AoiBound) -> String {
    let mut out = format!("{name}: no policy's mean slot AoI is below these, on any seed\n");
    out += &format!(
        "  episode (its tasks, then done)  {:.3} slots (at an episode of {} slots)\n",
        b.episode_mean_slot_aoi, b.episode_slots
    );
    out += &format!(
        "  long run (tasks forever)        {:.3} slots\n",
        b.long_run_mean_slot_aoi
    );
    out += &format!(
        "  from: {:.3} completions a slot (every CPU pooled, the HAP's capped by what the \
         backhaul brings), an age of at least {} slots after a completion, every task done in no fewer than {} slots (docs/bound.md)\n",
        b.completions_per_slot, b.min_age_after_completion_slots, b.min_episode_slots
    );
    out
}

/// A paired comparison of policies.
pub fn comparison(c: &Comparison) -> String {
    let mut out = format!(
        "{}: {} paired seeds (indices {}..{}), mean slot AoI in slots\n",
        c.scenario,
        c.seeds,
        c.first_seed,
        c.first_seed + c.seeds
    );
    out += &format!(
        "  {:<24} {:>16} {:>26} {:>12}\n",
        "policy",
        "mean ± s.e.",
        format!("vs {} (paired) ± s.e.", c.reference),
        "above bound"
    );
    for r in &c.rows {
        let vs = if r.policy == c.reference {
            "—".to_owned()
        } else {
            format!(
                "{:+.3} ± {:.3} ({:+.1} %)",
                r.difference, r.difference_std_error, r.difference_percent
            )
        };
        out += &format!(
            "  {:<24} {:>16} {:>26} {:>10.0} %\n",
            r.policy,
            format!("{:.3} ± {:.3}", r.mean_slot_aoi, r.std_error),
            vs,
            r.above_bound_percent
        );
    }
    out += &format!(
        "  {:<24} {:>16}   (valid for every policy on every seed; long run {:.3})\n",
        "lower bound",
        format!("{:.3}", c.bound.episode_mean_slot_aoi),
        c.bound.long_run_mean_slot_aoi
    );
    out
}

/// `bench scale`: every point, the exponents, and where the files are.
pub fn scale(r: &crate::bench::scale::ScaleReport, out: &std::path::Path) -> String {
    let mut s = String::new();
    for p in &r.slots {
        s += &format!(
            "slots: {:>6} users, {} {} ({}): {:.1} slots/s, {:.2} us per user-slot, peak {}\n",
            p.users,
            p.policy,
            p.timing,
            p.path,
            p.slots_per_sec,
            p.us_per_user_slot,
            p.peak_rss_mib
                .map_or("unknown".to_owned(), |m| format!("{m:.1} MiB")),
        );
    }
    for (line, e) in &r.exponents {
        s += &format!("work per slot ~ users^{e:.2} from 1000 users ({line})\n");
    }
    for h in &r.hold {
        s += &hold(h);
    }
    s + &format!("wrote {}\n", out.display())
}
