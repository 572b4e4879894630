//! The coordinate ascent's moves over one UAV's powers (the solver of [`super`]): one link
//! over its candidate powers, power moved between a user's two links, and two users of one
//! subchannel moved jointly; each move is taken only if it raises the objective, and is
//! skipped where the solve's `Stamps` know it improves nothing. A trial recomputes only the rates its
//! powers change, from the solve's SIC structure.

use super::super::stamps::Move;
use super::{LEVELS, MIN_GAIN, NOT_IN_TRIAL, PAIR_LEVELS, PowerProblem, RadioConstants};

impl PowerProblem {
    /// Makes move `m` of link `l` unless it is known to improve nothing (`Stamps`: what it
    /// reads has not changed since it last found nothing); whether it moved.
    pub(super) fn try_move(&mut self, k: &RadioConstants, l: usize, m: Move) -> bool {
        let n = self.links[l].subchannel;
        let partner = match m {
            Move::Split => self.next_link_of_user(l),
            Move::Link | Move::Pairs => None,
        };
        let cells = [n, partner.map_or(n, |j| self.links[j].subchannel)];
        let (links, on) = (&self.links, &self.structure.cells);
        let users = cells
            .iter()
            .flat_map(|&c| on[c].iter().map(|&j| links[j].user));
        if self.stamps.known_idle(l, m, &cells, users) {
            return false;
        }
        let moved = match m {
            Move::Link => self.improve_link(k, l),
            Move::Split => self.improve_split(k, l),
            Move::Pairs => self.improve_pairs(k, l),
        };
        self.stamps.record(l, m, moved);
        moved
    }

    /// The next link of link `l`'s user, if it has one.
    fn next_link_of_user(&self, l: usize) -> Option<usize> {
        let user = self.links[l].user;
        (l + 1..self.links.len()).find(|&j| self.links[j].user == user)
    }

    /// Moves link `l` to its best candidate power if that raises the objective; whether it
    /// moved.
    fn improve_link(&mut self, k: &RadioConstants, l: usize) -> bool {
        let n = self.links[l].subchannel;
        self.cell.clear();
        self.cell.extend_from_slice(&self.structure.cells[n]);
        let current = self.links[l].power_w;
        let user = self.links[l].user;
        let room = (k.max_power_w - (self.user_powers[user] - current)).max(0.0);
        let base = self.cell_value(k, l, current);
        let mut best = (base, current);
        let finishing = self.finishing_power_w(k, l);
        let candidates = (0..=LEVELS)
            .map(|i| room * i as f64 / LEVELS as f64)
            .chain(finishing.filter(|&p| p < room));
        for p in candidates {
            let value = self.cell_value(k, l, p);
            if value > best.0 + MIN_GAIN * best.0.abs().max(f64::MIN_POSITIVE) {
                best = (value, p);
            }
        }
        if best.1 == current {
            return false;
        }
        self.set_power(k, l, best.1);
        true
    }

    /// Moves power between link `l` and the next link of its user (if it has one) — the move
    /// a single link cannot make at C3's bound: the pair's power plus the user's unused power
    /// is split in [`LEVELS`] even steps; takes the best split if it raises the objective.
    fn improve_split(&mut self, k: &RadioConstants, l: usize) -> bool {
        let user = self.links[l].user;
        let Some(m) = self.next_link_of_user(l) else {
            return false;
        };
        let (pl, pm) = (self.links[l].power_w, self.links[m].power_w);
        let total = pl + pm + (k.max_power_w - self.user_powers[user]).max(0.0);
        let mut best = (self.trial_value(k, [(l, pl), (m, pm)]), pl, pm);
        for i in 0..=LEVELS {
            let a = total * i as f64 / LEVELS as f64;
            let value = self.trial_value(k, [(l, a), (m, total - a)]);
            if value > best.0 + MIN_GAIN * best.0.abs().max(f64::MIN_POSITIVE) {
                best = (value, a, total - a);
            }
        }
        if (best.1, best.2) == (pl, pm) {
            return false;
        }
        for (j, p) in [(l, best.1), (m, best.2)] {
            self.user_powers[user] += p - self.links[j].power_w;
            self.links[j].power_w = p;
        }
        self.stamps.touch_user(user);
        self.refresh_rates(k, [self.links[l].subchannel, self.links[m].subchannel]);
        true
    }

    /// Moves link `l` jointly with each later link of its cell (another user's): both over a
    /// coarse grid of [`PAIR_LEVELS`] steps of what C3 leaves each — the move a single link
    /// cannot make where one user's power is worth lowering only if another's is lowered too.
    fn improve_pairs(&mut self, k: &RadioConstants, l: usize) -> bool {
        let n = self.links[l].subchannel;
        let mut moved = false;
        for m in l + 1..self.links.len() {
            let (a, b) = (&self.links[l], &self.links[m]);
            if b.subchannel != n || b.user == a.user {
                continue;
            }
            let (pl, pm) = (a.power_w, b.power_w);
            let room = |p: &Self, j: usize| {
                let link = &p.links[j];
                (k.max_power_w - (p.user_powers[link.user] - link.power_w)).max(0.0)
            };
            let (rl, rm) = (room(self, l), room(self, m));
            let mut best = (self.trial_value(k, [(l, pl), (m, pm)]), pl, pm);
            self.fill_line_rates(k, [(l, rl), (m, rm)]);
            for i in 0..=PAIR_LEVELS {
                for j in 0..=PAIR_LEVELS {
                    let (x, y) = (pair_step(rl, i), pair_step(rm, j));
                    let value = self.trial_value_at(k, [(l, x), (m, y)], Some((i, j)));
                    if value > best.0 + MIN_GAIN * best.0.abs().max(f64::MIN_POSITIVE) {
                        best = (value, x, y);
                    }
                }
            }
            if (best.1, best.2) != (pl, pm) {
                for (j, p) in [(l, best.1), (m, best.2)] {
                    let u = self.links[j].user;
                    self.user_powers[u] += p - self.links[j].power_w;
                    self.links[j].power_w = p;
                    self.stamps.touch_user(u);
                }
                self.refresh_rates(k, [n, n]);
                moved = true;
            }
        }
        moved
    }

    /// The worth the users on the subchannels of the two `changes` deliver with those links
    /// at those powers, every other link held. A link neither change moves keeps its rate.
    fn trial_value(&mut self, k: &RadioConstants, changes: [(usize, f64); 2]) -> f64 {
        self.trial_value_at(k, changes, None)
    }

    /// For a joint move of two links of one subchannel over the pair grid (`(link, room)`
    /// each): every link of the subchannel whose rate reads one of the two powers and not
    /// the other, its rate at each of that power's grid steps — nine rates where the grid
    /// would compute eighty-one, the same numbers.
    fn fill_line_rates(&mut self, k: &RadioConstants, pair: [(usize, f64); 2]) {
        let n = self.links[pair[0].0].subchannel;
        let (len, steps) = (self.structure.cells[n].len(), PAIR_LEVELS + 1);
        self.line_rates.clear();
        self.line_rates.resize(2 * len * steps, f64::NAN);
        for (side, &(c, room)) in pair.iter().enumerate() {
            let other = pair[1 - side].0;
            let saved = self.links[c].power_w;
            for pos in 0..len {
                let j = self.structure.cells[n][pos];
                if !self.structure.moves(c, j) || self.structure.moves(other, j) {
                    continue;
                }
                for s in 0..steps {
                    self.links[c].power_w = pair_step(room, s);
                    self.line_rates[(side * len + pos) * steps + s] = self.rate_of(k, j);
                }
            }
            self.links[c].power_w = saved;
        }
    }

    /// [`Self::trial_value`]; at `grid`, the steps of a joint move on one subchannel whose
    /// one-power rates [`Self::fill_line_rates`] holds, those taken from it.
    fn trial_value_at(
        &mut self,
        k: &RadioConstants,
        changes: [(usize, f64); 2],
        grid: Option<(usize, usize)>,
    ) -> f64 {
        let saved = changes.map(|(l, _)| self.links[l].power_w);
        for &(l, p) in &changes {
            self.links[l].power_w = p;
        }
        let touched = changes.map(|(l, _)| self.links[l].subchannel);
        self.structure.merge_cells(touched);
        // Per user on the touched subchannels, its rate with the trial's changes.
        let mut trial = std::mem::take(&mut self.trial_rates);
        trial.clear();
        let (len, steps) = (self.structure.merged.len(), PAIR_LEVELS + 1);
        for i in 0..len {
            let j = self.structure.merged[i];
            let by = changes.map(|(c, _)| self.structure.moves(c, j));
            let d = if by[0] || by[1] {
                let rate = match grid {
                    Some((a, _)) if !by[1] => self.line_rates[i * steps + a],
                    Some((_, b)) if !by[0] => self.line_rates[(len + i) * steps + b],
                    _ => self.rate_of(k, j),
                };
                rate - self.rates[j]
            } else {
                0.0
            };
            let u = self.links[j].user;
            match self.trial_slot[u] {
                NOT_IN_TRIAL => {
                    self.trial_slot[u] = trial.len();
                    trial.push((u, self.user_rates[u] + d));
                }
                t => trial[t].1 += d,
            }
        }
        for ((l, _), p) in changes.into_iter().zip(saved) {
            self.links[l].power_w = p;
        }
        for &(u, _) in &trial {
            self.trial_slot[u] = NOT_IN_TRIAL;
        }
        let value = trial
            .iter()
            .map(|&(u, rate)| self.users[u].value(rate * k.slot_s))
            .sum();
        self.trial_rates = trial;
        value
    }

    /// The rates of the links on the subchannels `cells`, whose powers moved (no other
    /// link's rate reads them, so every other kept rate is already its rate to the bit),
    /// then every user's rate sum again in link order; stamps what changed.
    fn refresh_rates(&mut self, k: &RadioConstants, cells: [usize; 2]) {
        let distinct = if cells[0] == cells[1] { 1 } else { 2 };
        for &n in &cells[..distinct] {
            self.stamps.touch_cell(n);
            for i in 0..self.structure.cells[n].len() {
                let j = self.structure.cells[n][i];
                self.rates[j] = self.rate_of(k, j);
            }
        }
        self.sums.clear();
        self.sums.resize(self.users.len(), 0.0);
        for (link, &r) in self.links.iter().zip(&self.rates) {
            self.sums[link.user] += r;
        }
        for u in 0..self.users.len() {
            if self.sums[u].to_bits() != self.user_rates[u].to_bits() {
                self.stamps.touch_user(u);
            }
        }
        std::mem::swap(&mut self.sums, &mut self.user_rates);
    }

    /// The worth the cell of link `l` delivers with `l` at `power_w`, every other link held:
    /// the users on the cell, each with its other links' rates unchanged.
    fn cell_value(&mut self, k: &RadioConstants, l: usize, power_w: f64) -> f64 {
        let saved = self.links[l].power_w;
        self.links[l].power_w = power_w;
        self.cell_rates.clear();
        for i in 0..self.cell.len() {
            let j = self.cell[i];
            let r = if self.structure.moves(l, j) {
                self.rate_of(k, j)
            } else {
                self.rates[j]
            };
            self.cell_rates.push(r);
        }
        self.links[l].power_w = saved;
        let mut value = 0.0;
        for (i, &j) in self.cell.iter().enumerate() {
            let u = self.links[j].user;
            let rate = self.user_rates[u] - self.rates[j] + self.cell_rates[i];
            let user = &self.users[u];
            value += user.value(rate * k.slot_s);
        }
        value
    }

    /// The power at which link `l`, its interference held, brings its user's delivered bits
    /// exactly to what it has left; `None` when its other links deliver that already.
    fn finishing_power_w(&self, k: &RadioConstants, l: usize) -> Option<f64> {
        let link = &self.links[l];
        let user = &self.users[link.user];
        let others = self.user_rates[link.user] - self.rates[l];
        let needed_bps = user.useful_bits / k.slot_s - others;
        if needed_bps <= 0.0 {
            return None;
        }
        let sinr = (needed_bps / k.bandwidth_hz).exp2() - 1.0;
        let later: f64 = self.structure.interferers[l]
            .iter()
            .map(|&j| self.links[j].gain_est * self.links[j].power_w)
            .sum();
        let gain = k.robust_factor * link.gain_est;
        (gain > 0.0).then(|| sinr * (later + self.interference[link.subchannel] + 1.0) / gain)
    }

    /// Sets link `l`'s power and refreshes the rates of its cell.
    fn set_power(&mut self, k: &RadioConstants, l: usize, power_w: f64) {
        let user = self.links[l].user;
        self.user_powers[user] += power_w - self.links[l].power_w;
        self.links[l].power_w = power_w;
        self.stamps.touch_cell(self.links[l].subchannel);
        for i in 0..self.cell.len() {
            let j = self.cell[i];
            self.stamps.touch_user(self.links[j].user);
            if !self.structure.moves(l, j) {
                continue;
            }
            let r = self.rate_of(k, j);
            self.user_rates[self.links[j].user] += r - self.rates[j];
            self.rates[j] = r;
        }
    }
}

/// Step `i` of [`PAIR_LEVELS`] of a joint move's grid over `room` W.
fn pair_step(room: f64, i: usize) -> f64 {
    room * i as f64 / PAIR_LEVELS as f64
}
