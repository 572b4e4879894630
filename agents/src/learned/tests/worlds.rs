//! Batched evaluation: a product and a network over many worlds' stacked rows give each world,
//! bit for bit, what they give its rows alone (`nets::product`, `Net::forward_worlds`), in
//! every kernel gemm picks; and stacking without the rule would not.

use crate::learned::architecture::Net;
use crate::learned::nets::{Mlp, Rows};
use crate::learned::shared::{Role, SharedNet};
use crate::learned::worlds::{GemmKernel, gemm_kernel, product};
use candle_core::{Device, Tensor};
use ntnsim_engine::{RandomStreams, StreamRng};
use ntnsim_env::{AgentSizes, NetworkSize};
use rand::RngExt;

fn random(rng: &mut StreamRng, rows: usize, cols: usize) -> Tensor {
    let v: Vec<f32> = (0..rows * cols)
        .map(|_| rng.random::<f32>() * 2.0 - 1.0)
        .collect();
    Tensor::from_vec(v, (rows, cols), &Device::Cpu).unwrap()
}

fn bits(t: &Tensor) -> Vec<u32> {
    let v = t.flatten_all().unwrap().to_vec1::<f32>().unwrap();
    v.iter().map(|x| x.to_bits()).collect()
}

/// Each world's rows of `stacked` against `alone(world)`: the values that differ.
fn differing(stacked: &Tensor, worlds: usize, alone: impl Fn(usize) -> Tensor) -> usize {
    let all = bits(stacked);
    let per = all.len() / worlds;
    (0..worlds)
        .map(|w| {
            let one = bits(&alone(w));
            assert_eq!(one.len(), per, "world {w}'s outputs");
            one.iter()
                .zip(&all[w * per..])
                .filter(|(a, b)| a != b)
                .count()
        })
        .sum()
}

#[test]
fn stacked_products_round_each_world_as_alone_in_every_kernel() {
    let mut rng = RandomStreams::new(5).stream("worlds");
    let (mut kernels, mut plain_differs) = (Vec::new(), 0);
    let mut shapes = Vec::new();
    for inner in [1, 3, 9, 70, 600] {
        for outputs in [1, 2, 8, 32] {
            for rows in [1, 2, 5, 16, 17, 40, 300] {
                shapes.push((rows, inner, outputs));
            }
        }
    }
    // One row and more outputs than the horizontal kernel takes: the vector–matrix kernel.
    shapes.extend([(1, 70, 300), (2, 70, 300), (1, 600, 300)]);
    for (rows, inner, outputs) in shapes {
        kernels.push(gemm_kernel(rows, inner, outputs));
        for worlds in [2, 3, 16] {
            let x = random(&mut rng, worlds * rows, inner);
            let wt = random(&mut rng, outputs, inner).t().unwrap();
            let alone = |w: usize| x.narrow(0, w * rows, rows).unwrap().matmul(&wt).unwrap();
            let ruled = product(&x, &wt, Rows::Worlds(worlds)).unwrap();
            assert_eq!(
                differing(&ruled, worlds, alone),
                0,
                "{worlds} worlds of [{rows}, {inner}] · [{inner}, {outputs}]"
            );
            plain_differs += differing(&x.matmul(&wt).unwrap(), worlds, alone);
        }
    }
    for k in [
        GemmKernel::Horizontal,
        GemmKernel::Elementwise,
        GemmKernel::Column,
        GemmKernel::Row,
        GemmKernel::Vertical,
    ] {
        assert!(kernels.contains(&k), "no shape of the {k:?} kernel");
    }
    // The rule is needed: one plain product over every world's rows rounds some otherwise.
    assert!(plain_differs > 0);
}

fn shared(role: Role, size: NetworkSize, rng: &mut StreamRng) -> (Net, usize) {
    let sizes = AgentSizes::for_size(size);
    let len = match role {
        Role::Uav(_) => sizes.uav_observation,
        _ => sizes.hap_observation,
    };
    (
        Net::Shared(SharedNet::new(role, size, 32, rng).unwrap()),
        len,
    )
}

#[test]
fn a_network_plays_many_worlds_as_each_alone() {
    let mut rng = RandomStreams::new(9).stream("worlds");
    let paper = NetworkSize {
        users: 40,
        uavs: 2,
        subchannels: 8,
        tasks_per_user: 5,
    };
    let tiny = NetworkSize {
        users: 1,
        uavs: 1,
        subchannels: 2,
        tasks_per_user: 1,
    };
    let mut nets = vec![
        shared(Role::Uav(1), paper, &mut rng),
        shared(Role::Hap, paper, &mut rng),
        shared(Role::Uav(0), tiny, &mut rng),
        shared(Role::Hap, tiny, &mut rng),
    ];
    let mlp = Mlp::new(&[64, 1024, 512, 16], true, &mut rng).unwrap();
    nets.push((Net::Mlp(mlp), 64));
    for (net, len) in &nets {
        for worlds in [2, 7] {
            // Observations in [0, 1), as the environment's are.
            let x = ((random(&mut rng, worlds, *len) + 1.0).unwrap() * 0.5).unwrap();
            let stacked = net.forward_worlds(&x, worlds).unwrap();
            let alone = |w: usize| net.forward(&x.narrow(0, w, 1).unwrap()).unwrap();
            assert_eq!(differing(&stacked, worlds, alone), 0, "{}", net.kind());
        }
    }
}
