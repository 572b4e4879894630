//! Small typed ids for the entities of the world, so that a user index can never be passed
//! where a UAV index is expected.

use std::fmt;

use serde::{Deserialize, Serialize};

macro_rules! id_type {
    ($(#[$doc:meta])* $name:ident($inner:ty), $prefix:literal) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
        #[serde(transparent)]
        pub struct $name(pub $inner);

        impl $name {
            /// The id as an index into a dense array.
            #[inline]
            pub fn index(self) -> usize {
                self.0 as usize
            }

            /// The id of the entity at `index`; `None` if it does not fit the id's range.
            pub fn from_index(index: usize) -> Option<Self> {
                <$inner>::try_from(index).ok().map($name)
            }

            /// The id of the entity at `index` of a world. A world's counts are validated to
            /// fit every id (`MAX_USERS`, `MAX_UAVS` and `MAX_SUBCHANNELS` of
            /// [`crate::world::config`]), so an index of one always fits; one that did not
            /// would be a bug, caught in debug builds.
            #[inline]
            pub fn at(index: usize) -> Self {
                debug_assert!(
                    <$inner>::try_from(index).is_ok(),
                    "index {index} beyond the id's range"
                );
                $name(index as $inner)
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, concat!($prefix, "{}"), self.0)
            }
        }
    };
}

id_type!(
    /// A ground user.
    UserId(u32), "user"
);
id_type!(
    /// A UAV base station.
    UavId(u16), "uav"
);
id_type!(
    /// A subchannel index (the same index at every UAV: the source of inter-cell interference).
    SubchannelId(u16), "sub"
);

/// The `index`-th task of a user (`s = 0..S` in the paper's notation, from zero here).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct TaskId {
    /// Its owner.
    pub user: UserId,
    /// Its number among its owner's tasks.
    pub index: u32,
}

impl TaskId {
    /// Its position `s` among its user's `S` task slots of the observation and action
    /// vectors: its index. A user is given at most `S` tasks (the next slot's tasks are drawn
    /// only while it has had fewer), so the index is always below `S`; the clamp to the last
    /// slot only keeps a task that broke that rule inside the vectors instead of past them.
    ///
    /// ```
    /// use ntnsim_models::ids::{TaskId, UserId};
    /// let task = |index| TaskId { user: UserId(0), index };
    /// assert_eq!(task(2).share_index(5), 2);
    /// assert_eq!(task(7).share_index(5), 4);
    /// ```
    #[inline]
    pub fn share_index(self, tasks_per_user: u32) -> usize {
        (self.index as usize).min((tasks_per_user as usize).saturating_sub(1))
    }
}

impl fmt::Display for TaskId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}.task{}", self.user, self.index)
    }
}
