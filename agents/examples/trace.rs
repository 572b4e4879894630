//! Prints a few slots of one policy, for debugging policies.
use ntnsim_agents::baselines::{GreedyPolicy, RandomPolicy};
use ntnsim_agents::{Policy, action_buffers};
use ntnsim_env::Env;
use ntnsim_models::world::WorldConfig;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let which = std::env::args().nth(1).unwrap_or_else(|| "greedy".into());
    let mut cfg = WorldConfig::default();
    cfg.users.count = std::env::args().nth(2).map_or(6, |s| s.parse().unwrap());
    cfg.horizon_slots = 30;
    let mut env = Env::new(cfg)?;
    let mut p: Box<dyn Policy> = if which == "greedy" {
        Box::new(GreedyPolicy::default())
    } else {
        Box::new(RandomPolicy::default())
    };
    env.reset(1)?;
    p.reset(1);
    let mut a = action_buffers(&env);
    while !env.is_done() {
        p.act(&env, &mut a);
        let r = env.step(&a)?;
        let w = env.world();
        println!(
            "slot {} reward {:.2} done {} out {} clips {:?} links {} bits {:?}",
            r.info.slot,
            r.reward,
            r.info.completions,
            r.info.outages,
            r.info.clips.iter().filter(|c| c.1 > 0).collect::<Vec<_>>(),
            w.plan().links.len(),
            w.bits_breakdown()
        );
        if std::env::args().nth(3).is_some() {
            for l in &w.plan().links {
                println!("   {:?}", l);
            }
        }
        if std::env::args().nth(3).is_some() {
            println!(
                "   shares uav {:?} hap {:?} bh {:?}",
                w.plan().uav_share,
                w.plan().hap_share,
                w.plan().backhaul_power_w
            );
        }
    }
    Ok(())
}
