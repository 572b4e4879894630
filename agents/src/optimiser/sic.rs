//! The SIC structure of one UAV's links in a power solve: which links interfere with which
//! on a subchannel under the world's decoding order (MODEL.md "NOMA", the SIC rule of
//! `(userdatarate)`), computed once a solve — a solve changes powers only, never the links,
//! their gains or their subchannels — so that a trial recomputes only the rates it changes.
//! Every list is in link order, the order the general rate sums in, so a rate computed from
//! it is the same number to the bit.

/// What the SIC order makes of the links, computed once a solve (the links, their gains and
/// subchannels do not change during one): per link, the links decoded after it on its
/// subchannel, and which links' rates a power moves.
#[derive(Debug, Clone, Default)]
pub(crate) struct Structure {
    /// Per link, the links interfering with it (its subchannel's, decoded after it).
    pub(crate) interferers: Vec<Vec<usize>>,
    /// Per subchannel, its links.
    pub(crate) cells: Vec<Vec<usize>>,
    /// `moves[c * L + j]`: whether link `j`'s rate depends on link `c`'s power (`j` is `c`,
    /// or `c` interferes with it).
    moves: Vec<bool>,
    /// The merged links of two subchannels, a trial's scratch.
    pub(crate) merged: Vec<usize>,
}

impl Structure {
    /// Forgets every link, keeping the buffers: `count` links on `subchannels` subchannels,
    /// each its own rate's mover.
    pub(crate) fn reset(&mut self, count: usize, subchannels: usize) {
        self.cells.iter_mut().for_each(Vec::clear);
        self.cells.resize_with(subchannels, Vec::new);
        self.interferers.iter_mut().for_each(Vec::clear);
        self.interferers.resize_with(count, Vec::new);
        self.moves.clear();
        self.moves.resize(count * count, false);
        for l in 0..count {
            self.moves[l * count + l] = true;
        }
    }

    /// Puts link `l` (the next in link order) on `subchannel`.
    pub(crate) fn add_link(&mut self, l: usize, subchannel: usize) {
        self.cells[subchannel].push(l);
    }

    /// Records that link `j` (the next in link order among `l`'s) is decoded after `l`, so
    /// `j` interferes with `l` and moves its rate.
    pub(crate) fn add_interferer(&mut self, l: usize, j: usize) {
        self.interferers[l].push(j);
        let count = self.interferers.len();
        self.moves[j * count + l] = true;
    }

    /// Whether link `j`'s rate depends on link `c`'s power.
    pub(crate) fn moves(&self, c: usize, j: usize) -> bool {
        self.moves[c * self.interferers.len() + j]
    }

    /// The links of subchannels `a` and `b` (once if the same), in link order, into
    /// `merged`.
    pub(crate) fn merge_cells(&mut self, [a, b]: [usize; 2]) {
        self.merged.clear();
        if a == b {
            self.merged.extend_from_slice(&self.cells[a]);
            return;
        }
        let (x, y) = (&self.cells[a], &self.cells[b]);
        let (mut i, mut j) = (0, 0);
        while i < x.len() || j < y.len() {
            if j == y.len() || (i < x.len() && x[i] < y[j]) {
                self.merged.push(x[i]);
                i += 1;
            } else {
                self.merged.push(y[j]);
                j += 1;
            }
        }
    }
}
