//! A trained policy at run time: the actors acting deterministically (no exploration noise),
//! composed with their demonstrator when they were trained as its correction. A checkpoint
//! or an exported policy folder loads into one ([`super::checkpoint::Loaded::policy`]).

use candle_core::{Device, Tensor};

use super::config::{Algorithm, GuideConfig, GuideMode};
use super::guide::compose_residual;
use super::nets::Mlp;
use super::priority::PriorityComposer;
use crate::Policy;

/// Trained actors acting deterministically (no exploration noise).
pub struct LearnedPolicy {
    actors: Vec<Mlp>,
    name: String,
    /// What turns residual actors' corrections into actions.
    guide: Option<RunGuide>,
}

/// The demonstrator a residual actor corrects, at run time.
enum RunGuide {
    /// [`GuideMode::Residual`]: the demonstrator's actions, corrected value by value.
    Residual {
        demonstrator: Box<dyn Policy>,
        scale: f64,
        actions: Vec<Vec<f32>>,
    },
    /// [`GuideMode::Priority`]: the actors' outputs are corrections for the composer.
    Priority {
        composer: PriorityComposer,
        corrections: Vec<Vec<f32>>,
    },
}

impl LearnedPolicy {
    /// A policy from actors (one per agent, in the environment's agent order) trained by
    /// `algorithm` with `guide` (a residual actor's demonstrator comes back to life here).
    pub fn new(
        actors: Vec<Mlp>,
        algorithm: Algorithm,
        guide: Option<&GuideConfig>,
    ) -> LearnedPolicy {
        let algo = format!("{algorithm:?}").to_lowercase();
        let run_guide = guide.and_then(|g| match g.mode {
            GuideMode::Clone => None,
            GuideMode::Residual => Some(RunGuide::Residual {
                demonstrator: g.demonstrator.policy(),
                scale: g.residual_scale,
                actions: Vec::new(),
            }),
            GuideMode::Priority => {
                PriorityComposer::of(Some(g)).map(|composer| RunGuide::Priority {
                    composer,
                    corrections: Vec::new(),
                })
            }
        });
        let name = match (&run_guide, guide) {
            (Some(RunGuide::Residual { .. }), Some(g)) => format!("{algo}+{:?}", g.demonstrator),
            (Some(RunGuide::Priority { .. }), Some(g)) => {
                format!("{algo}+{:?}-priority", g.demonstrator)
            }
            _ => algo,
        };
        LearnedPolicy {
            actors,
            name: name.to_lowercase(),
            guide: run_guide,
        }
    }
}

impl Policy for LearnedPolicy {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self, seed: u64) {
        match self.guide.as_mut() {
            Some(RunGuide::Residual { demonstrator, .. }) => demonstrator.reset(seed),
            Some(RunGuide::Priority { composer, .. }) => composer.reset(seed),
            None => {}
        }
    }

    fn act(&mut self, env: &ntnsim_models::world::Env, actions: &mut [Vec<f32>]) {
        match self.guide.as_mut() {
            Some(RunGuide::Residual {
                demonstrator,
                actions: demo,
                ..
            }) => {
                if demo.len() != actions.len() {
                    *demo = actions.to_vec();
                }
                demonstrator.act(env, demo);
            }
            Some(RunGuide::Priority { corrections, .. }) if corrections.len() != actions.len() => {
                *corrections = actions.to_vec();
            }
            _ => {}
        }
        let outputs = match self.guide.as_mut() {
            Some(RunGuide::Priority { corrections, .. }) => &mut corrections[..],
            _ => &mut *actions,
        };
        for (i, (actor, out)) in self.actors.iter().zip(outputs.iter_mut()).enumerate() {
            let obs = &env.observations()[i];
            // Sizes were checked against the environment when the checkpoint was loaded.
            let y = Tensor::from_vec(obs.clone(), (1, obs.len()), &Device::Cpu)
                .and_then(|x| actor.forward(&x))
                .and_then(|y| y.flatten_all())
                .and_then(|y| y.to_vec1::<f32>());
            match y {
                Ok(v) if v.len() == out.len() => out.copy_from_slice(&v),
                _ => out.fill(0.0),
            }
        }
        match self.guide.as_mut() {
            Some(RunGuide::Residual {
                scale,
                actions: demo,
                ..
            }) => {
                for (out, d) in actions.iter_mut().zip(demo.iter()) {
                    compose_residual(d, *scale, out);
                }
            }
            Some(RunGuide::Priority {
                composer,
                corrections,
            }) => composer.compose(env, corrections, actions),
            None => {}
        }
    }
}
