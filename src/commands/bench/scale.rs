//! `ntnsim bench scale`: the scaling study, each slots point measured in a child
//! `ntnsim bench slots` of this very binary (so that its peak memory is its own).

use std::path::{Path, PathBuf};
use std::process::Command;

use clap::Args;
use ntnsim_bench::scale::{ScaleReport, ScaleSetup, SlotsJob};
use ntnsim_bench::slots::SlotsReport;
use ntnsim_models::world::Timing;

use super::super::{Failure, blamed};

#[derive(Args, Debug)]
pub(crate) struct ScaleArgs {
    /// Where the files go (a new folder, or one ntnsim wrote with --force).
    #[arg(long)]
    out: PathBuf,
    /// Replace --out if ntnsim wrote it.
    #[arg(long)]
    force: bool,
    /// The user counts.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "10,100,1000,10000,100000"
    )]
    #[arg(value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100000))]
    users: Vec<usize>,
    /// UAVs at every user count.
    #[arg(long, default_value_t = 8, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1024))]
    uavs: usize,
    /// Subchannels per UAV at every user count.
    #[arg(long, default_value_t = 32, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1024))]
    subchannels: usize,
    /// Policies (each in both timings).
    #[arg(
        long = "policy",
        value_delimiter = ',',
        default_value = "greedy,max_age"
    )]
    policies: Vec<String>,
    /// Pending-event counts of the hold model.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "100,1000,10000,100000,1000000"
    )]
    #[arg(value_parser = clap::value_parser!(u32).range(1..=10_000_000))]
    pending: Vec<u32>,
    /// Events per timed hold run (at least 4 x the pending count).
    #[arg(long, default_value_t = 5_000_000, value_parser = clap::value_parser!(u64).range(1..=100_000_000_000))]
    events: u64,
    /// Timed runs per point; the median is kept.
    #[arg(long, default_value_t = 3, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100))]
    runs: usize,
    /// User-slots per timed run (slots = this / users, within 10..=20000).
    #[arg(long, default_value_t = 2_000_000, value_parser = clap::value_parser!(u64).range(1..=1_000_000_000_000))]
    user_slots: u64,
}

pub(crate) fn execute(a: ScaleArgs) -> Result<(), Failure> {
    let setup = ScaleSetup {
        users: a.users,
        uavs: a.uavs,
        subchannels: a.subchannels,
        policies: a.policies,
        pending: a.pending,
        hold_events: a.events,
        runs: a.runs,
        user_slots: a.user_slots,
        out: a.out.clone(),
        force: a.force,
    };
    let r = ntnsim_bench::scale::run(&setup, &mut measure_in_child).map_err(blamed)?;
    print!("{}", render(&r, &a.out));
    Ok(())
}

/// Measures one slots point in a child `ntnsim bench slots --json` and reads its report.
fn measure_in_child(job: &SlotsJob) -> Result<SlotsReport, String> {
    let exe = std::env::current_exe().map_err(|e| format!("cannot find this executable: {e}"))?;
    let (users, uavs, subchannels) = job.setup.size;
    let mut cmd = Command::new(exe);
    cmd.args(["bench", "slots", "--json", "--policy", &job.setup.policy]);
    for (flag, value) in [
        ("--users", users as u64),
        ("--uavs", uavs as u64),
        ("--subchannels", subchannels as u64),
        ("--slots", job.slots),
        ("--runs", job.runs as u64),
    ] {
        cmd.args([flag, &value.to_string()]);
    }
    if job.setup.timing == Timing::Event {
        cmd.arg("--event");
    }
    if job.setup.dense {
        cmd.arg("--dense");
    }
    let out = cmd.output().map_err(|e| format!("{cmd:?}: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "{cmd:?}: {}",
            String::from_utf8_lossy(&out.stderr).trim_end()
        ));
    }
    serde_json::from_slice(&out.stdout).map_err(|e| format!("{cmd:?}: its JSON: {e}"))
}

/// Every point, the exponents, and where the files are.
fn render(r: &ScaleReport, out: &Path) -> String {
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
        s += &super::hold(h);
    }
    s + &format!("wrote {}\n", out.display())
}
