//! A bad action, named precisely: the wrong number of agents or values, a NaN or an
//! infinity, a decision field of the wrong length or a link the slot cannot have. Both the
//! dense action vectors ([`crate::Env::step`]) and the sparse decisions
//! ([`crate::Env::step_decision`]) are checked before anything changes, and refused with one
//! of these.

/// Checks `actions` against `expected` (each agent's name and action length, in order): one
/// vector per agent, each of its length, every value finite — the checks [`crate::Env::step`]
/// makes, for any vectors laid out per agent (an action interface's, too).
pub fn check_actions<'n>(
    expected: impl ExactSizeIterator<Item = (&'n str, usize)>,
    actions: &[Vec<f32>],
) -> Result<(), ActionError> {
    if actions.len() != expected.len() {
        return Err(ActionError::AgentCount {
            expected: expected.len(),
            got: actions.len(),
        });
    }
    for ((agent, size), a) in expected.zip(actions) {
        if a.len() != size {
            return Err(ActionError::Length {
                agent: agent.to_owned(),
                expected: size,
                got: a.len(),
            });
        }
        // The common case, all finite, in one vectorizable pass; the index only on failure.
        if a.iter().fold(true, |ok, v| ok & v.is_finite()) {
            continue;
        }
        if let Some((index, &value)) = a.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(ActionError::NotFinite {
                agent: agent.to_owned(),
                index,
                value,
            });
        }
    }
    Ok(())
}

/// A bad action, named precisely.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ActionError {
    /// Not one action vector per agent.
    #[error("expected one action vector per agent ({expected}), got {got}")]
    AgentCount {
        /// Agents.
        expected: usize,
        /// Vectors given.
        got: usize,
    },
    /// An action vector of the wrong length.
    #[error("agent {agent}: expected {expected} action values, got {got}")]
    Length {
        /// The agent's name.
        agent: String,
        /// Its action size.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A NaN or infinite value.
    #[error("agent {agent}: action value {index} is {value}, not a finite number")]
    NotFinite {
        /// The agent's name.
        agent: String,
        /// The index in its vector.
        index: usize,
        /// The value.
        value: f32,
    },
    /// A [`crate::Decision`] field of the wrong length.
    #[error("decision: {field} has {got} values, expected {expected}")]
    DecisionLength {
        /// The field.
        field: &'static str,
        /// Its length for this environment.
        expected: usize,
        /// What was given.
        got: usize,
    },
    /// A NaN or infinite value in a [`crate::Decision`].
    #[error("decision: {field}[{index}] is {value}, not a finite number")]
    DecisionNotFinite {
        /// The field.
        field: &'static str,
        /// The index in it.
        index: usize,
        /// The value.
        value: f32,
    },
    /// A chosen link the slot cannot have.
    #[error("decision: the link of user {user} on subchannel {subchannel}: {reason}")]
    DecisionLink {
        /// The user.
        user: u32,
        /// The subchannel.
        subchannel: u16,
        /// Why it is refused.
        reason: String,
    },
}
