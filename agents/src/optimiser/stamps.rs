//! When the power solve's state last changed, and when each of its moves last found nothing:
//! a move that improved nothing improves nothing again until a power or a rate it reads
//! changes, so the solver skips it. The solve visits the same points and ends at the same
//! powers, bit for bit, with fewer trials.
//!
//! A move of link `l` reads the powers and rates of the links on one or two subchannels and
//! the rate and power sums of those links' users; everything else it reads (the users'
//! worths and bits, the gains, the SIC structure, the other UAVs' interference) is fixed for
//! a solve. So the state's clock is stamped per subchannel (a power on it changed, and with
//! it its links' rates) and per user (its rate sum or its power sum changed).

/// The moves of the coordinate ascent, each made per link.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Move {
    /// One link's power over its candidates.
    Link = 0,
    /// Power moved between a user's two links.
    Split = 1,
    /// Two users of one subchannel moved jointly.
    Pairs = 2,
}

/// The clocks of one solve.
#[derive(Debug, Clone, Default)]
pub(crate) struct Stamps {
    /// Counts the changes.
    clock: u64,
    /// Per subchannel, the clock when a power on it last changed.
    cells: Vec<u64>,
    /// Per user, the clock when its rate sum or power sum last changed.
    users: Vec<u64>,
    /// Per link and [`Move`], the clock when that move last improved nothing (0: not since
    /// the solve began).
    idle: Vec<[u64; 3]>,
    /// Moves skipped this solve.
    skipped: u64,
    /// Never skip (the tests' reference: the solve that makes every move).
    #[cfg(test)]
    pub(crate) never_skip: bool,
}

impl Stamps {
    /// A new solve of `links` links, `users` users on `subchannels` subchannels: nothing known.
    pub(crate) fn reset(&mut self, links: usize, users: usize, subchannels: usize) {
        self.clock = 1;
        self.cells.clear();
        self.cells.resize(subchannels, 1);
        self.users.clear();
        self.users.resize(users, 1);
        self.idle.clear();
        self.idle.resize(links, [0; 3]);
        self.skipped = 0;
    }

    /// Moves skipped this solve.
    #[cfg(test)]
    pub(crate) fn skipped(&self) -> u64 {
        self.skipped
    }

    fn tick(&mut self) -> u64 {
        self.clock += 1;
        self.clock
    }

    /// A power on subchannel `n` changed.
    pub(crate) fn touch_cell(&mut self, n: usize) {
        self.cells[n] = self.tick();
    }

    /// User `u`'s rate sum or power sum changed.
    pub(crate) fn touch_user(&mut self, u: usize) {
        self.users[u] = self.tick();
    }

    /// Whether move `m` of link `l` is known to improve nothing: it did not when last made,
    /// and none of `cells` nor `users` (what it reads) has changed since.
    pub(crate) fn known_idle(
        &mut self,
        l: usize,
        m: Move,
        cells: &[usize],
        mut users: impl Iterator<Item = usize>,
    ) -> bool {
        #[cfg(test)]
        if self.never_skip {
            return false;
        }
        let since = self.idle[l][m as usize];
        let idle = since != 0
            && cells.iter().all(|&n| self.cells[n] <= since)
            && users.all(|u| self.users[u] <= since);
        self.skipped += u64::from(idle);
        idle
    }

    /// Move `m` of link `l` was made: whether it moved anything.
    pub(crate) fn record(&mut self, l: usize, m: Move, moved: bool) {
        self.idle[l][m as usize] = if moved { 0 } else { self.clock };
    }
}
