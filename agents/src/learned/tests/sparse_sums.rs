//! The sums the shared networks are built of, with their gradients, as worked by hand: a
//! gather (a sparse map of the flat inputs), `repeat_add` (a row added to a run of rows), and
//! an MLP over blocks of rows, which must equal the MLP over the concatenated, repeated rows.

use crate::learned::gather::Gather;
use crate::learned::nets::Mlp;
use crate::learned::repeat_add::repeat_add;
use candle_core::{Device, Tensor, Var};
use ntnsim_engine::RandomStreams;

fn tensor(values: &[f32], shape: (usize, usize)) -> Tensor {
    Tensor::from_vec(values.to_vec(), shape, &Device::Cpu).unwrap()
}

fn values(t: &Tensor) -> Vec<f32> {
    t.flatten_all().unwrap().to_vec1().unwrap()
}

/// `Σ out ⊙ c`, a loss whose gradient with respect to `out` is `c`.
fn weighted_sum(out: &Tensor, c: &[f32]) -> Tensor {
    let c = Tensor::from_vec(c.to_vec(), out.shape(), &Device::Cpu).unwrap();
    (out * c).unwrap().sum_all().unwrap()
}

#[test]
fn a_gather_sums_weighted_positions_and_its_gradient_is_the_transpose() {
    // Rows x = [1, 2, 3, 4] and [10, 20, 30, 40]. Entity 0: x0 − x2 = 1 − 3 = −2 (−20);
    // entity 1: ½x1 + ½x3 = 1 + 2 = 3 (30); entity 2 has no terms: 0.
    let g = Gather::new(4, 3, 1, |e, _| match e {
        0 => vec![(0, 1.0), (2, -1.0)],
        1 => vec![(1, 0.5), (3, 0.5)],
        _ => vec![],
    })
    .unwrap();
    let x = Var::from_tensor(&tensor(&[1., 2., 3., 4., 10., 20., 30., 40.], (2, 4))).unwrap();
    let y = g.apply(x.as_tensor()).unwrap();
    assert_eq!(y.dims(), &[2, 3, 1]);
    assert_eq!(values(&y), vec![-2.0, 3.0, 0.0, -20.0, 30.0, 0.0]);
    // L = 2·y0 + 3·y1 + 5·y2 per row: ∂L/∂x0 = 2, ∂x1 = 3·½ = 1.5, ∂x2 = −2, ∂x3 = 1.5.
    let loss = weighted_sum(&y, &[2., 3., 5., 2., 3., 5.]);
    let grads = loss.backward().unwrap();
    let dx = grads.get(x.as_tensor()).expect("a gradient for x");
    assert_eq!(values(dx), vec![2.0, 1.5, -2.0, 1.5, 2.0, 1.5, -2.0, 1.5]);
    assert!(Gather::new(4, 1, 1, |_, _| vec![(4, 1.0)]).is_err());
    let wrong = tensor(&[1., 2., 3.], (1, 3));
    assert!(g.apply(&wrong).is_err());
}

#[test]
fn repeat_add_adds_a_row_to_its_run_and_sums_the_gradient_over_it() {
    // small [[1, 2], [3, 4]] over 4 rows: runs of 2. Row 2 = [3 + 50, 4 + 60] = [53, 64].
    let small = Var::from_tensor(&tensor(&[1., 2., 3., 4.], (2, 2))).unwrap();
    let big = Var::from_tensor(&tensor(&[10., 20., 30., 40., 50., 60., 70., 80.], (4, 2))).unwrap();
    let out = repeat_add(small.as_tensor(), big.as_tensor()).unwrap();
    assert_eq!(values(&out), vec![11., 22., 31., 42., 53., 64., 73., 84.]);
    // L = Σ out ⊙ c, c = [[1, 2], [3, 4], [5, 6], [7, 8]]: ∂L/∂small = [[1 + 3, 2 + 4],
    // [5 + 7, 6 + 8]] = [[4, 6], [12, 14]], ∂L/∂big = c.
    let c = [1., 2., 3., 4., 5., 6., 7., 8.];
    let grads = weighted_sum(&out, &c).backward().unwrap();
    let ds = grads.get(small.as_tensor()).expect("∂small");
    assert_eq!(values(ds), vec![4., 6., 12., 14.]);
    assert_eq!(
        values(grads.get(big.as_tensor()).expect("∂big")),
        c.to_vec()
    );
    let three = tensor(&[0.; 6], (3, 2));
    assert!(repeat_add(small.as_tensor(), &three).is_err());
}

/// Rows of `[ctx | entity | slot]`: 2 samples, 3 entities, 4 slots; the concatenated rows
/// repeat a sample's context over its 12 slots and an entity's row over its 4.
fn blocks() -> (Tensor, Tensor, Tensor, Tensor) {
    let mut rng = RandomStreams::new(3).stream("blocks");
    let mut random = |n: usize| -> Vec<f32> {
        (0..n)
            .map(|_| rand::RngExt::random::<f32>(&mut rng) * 2.0 - 1.0)
            .collect()
    };
    let (ctx, ent, slot) = (random(2 * 2), random(6 * 3), random(24));
    let mut joined = Vec::with_capacity(24 * 6);
    for r in 0..24 {
        joined.extend_from_slice(&ctx[(r / 12) * 2..(r / 12) * 2 + 2]);
        joined.extend_from_slice(&ent[(r / 4) * 3..(r / 4) * 3 + 3]);
        joined.push(slot[r]);
    }
    (
        tensor(&ctx, (2, 2)),
        tensor(&ent, (6, 3)),
        tensor(&slot, (24, 1)),
        tensor(&joined, (24, 6)),
    )
}

#[test]
fn an_mlp_over_blocks_is_the_mlp_over_the_repeated_rows_and_so_are_its_gradients() {
    let mut rng = RandomStreams::new(5).stream("init");
    let mlp = Mlp::new(&[6, 5, 2], true, &mut rng).unwrap();
    let (ctx, ent, slot, joined) = blocks();
    // The blocks in the input's column order; the order they are given in is not the order
    // of their rows (the entity's block comes second and is not the coarsest).
    let split = mlp.forward_blocks(&[&ctx, &ent, &slot]).unwrap();
    let whole = mlp.forward(&joined).unwrap();
    assert_eq!(split.dims(), &[24, 2]);
    let c: Vec<f32> = (0..48).map(|k| (k % 7) as f32 - 3.0).collect();
    let (gs, gw) = (
        weighted_sum(&split, &c).backward().unwrap(),
        weighted_sum(&whole, &c).backward().unwrap(),
    );
    let near = |a: &[f32], b: &[f32]| a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-5);
    assert!(near(&values(&split), &values(&whole)));
    for v in mlp.vars() {
        let (a, b) = (gs.get(v.as_tensor()), gw.get(v.as_tensor()));
        assert!(
            near(&values(a.unwrap()), &values(b.unwrap())),
            "a weight's gradient"
        );
    }
    // The widths must make the input: 2 + 3 = 5 of 6.
    assert!(mlp.forward_blocks(&[&ctx, &ent]).is_err());
}
