//! Packet traversal of the renderer's batches: up to [`PACKET`] rays walk the tree
//! together (Wald et al. 2001's ray packets, over the wide nodes), so a node or a leaf
//! read from memory serves every ray of the packet that reaches it. Each node's planes
//! are decoded once ([`Form::planes`]) and tested against each active ray (the single
//! walk's slab test); the rays that hit each child come from transposing the rays' hit
//! masks ([`transpose`]); a child is
//! visited with the rays that hit it, nearest first by the least entry distance among
//! them, and skipped by a ray whose best hit lies before that distance. When no more
//! than [`ALONE`] rays are left active, each goes on by itself from the node
//! ([`walk_from`]): incoherent rays lose little, as in Embree's hybrid traversal.
//!
//! The answers are the single walk's but where the order of the visits decides: a tie
//! between hits at the same distance, and a hit that rounding puts just beyond its leaf
//! box's entry distance (skipped once a ray's best hit lies before it, which the single
//! walk and the packet may reach at different times). Crossval judges the two as it
//! judges two accelerators ([`crate::crossval::batch_report`]).

use super::traverse::{by_distance, walk_from, Form, Lean, Walker, Wide, STACK};
use super::wide::{LEAF, WIDTH};
use super::{Bvh, Tree};
use crate::ray::{Hit, Ray};
use arrayvec::ArrayVec;
use multiversion::multiversion;

/// The rays of a packet: one per bit of its masks.
pub const PACKET: usize = 32;

/// A packet with this many active rays or fewer hands them to the single walk.
const ALONE: u32 = 2;

/// (child reference, the rays that hit its box, their least entry distance).
type PacketStack = ArrayVec<(u32, u32, f32), STACK>;

/// [`super::traverse::traverse`] for each of `rays` (at most [`PACKET`]), walking together.
#[multiversion(targets("x86_64+avx2"))]
pub fn trace<const ANY: bool>(bvh: &Bvh, rays: &[Ray]) -> ArrayVec<Option<Hit>, PACKET> {
    let mut walkers: ArrayVec<Walker, PACKET> = rays.iter().map(|r| Walker::new(bvh, r)).collect();
    match &bvh.tree {
        Tree::Wide { nodes, leaves } => walk::<ANY, _>(bvh, &Wide { nodes, leaves }, &mut walkers),
        Tree::Lean { nodes, order } => walk::<ANY, _>(bvh, &Lean { nodes, order }, &mut walkers),
    }
    walkers.into_iter().map(|w| w.best).collect()
}

/// The bits set in `mask`, lowest first.
#[inline(always)]
fn bits(mut mask: u32) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        (mask != 0).then(|| {
            let i = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            i
        })
    })
}

/// The packet's walk over a tree of form `F`.
#[inline(always)]
fn walk<const ANY: bool, F: Form>(bvh: &Bvh, form: &F, walkers: &mut [Walker]) {
    let nodes = form.nodes();
    if nodes.is_empty() || walkers.is_empty() {
        return;
    }
    // The rays still searching (an any-hit search ends a ray at its first hit).
    let mut live = u32::MAX >> (32 - walkers.len());
    let mut stack = PacketStack::new();
    let (mut current, mut active) = (0u32, live);
    loop {
        if current & LEAF != 0 {
            let leaf = form.load(bvh, current);
            for i in bits(active) {
                if walkers[i].leaf::<ANY>(bvh, &leaf) {
                    live &= !(1 << i);
                }
            }
        } else if active.count_ones() <= ALONE {
            for i in bits(active) {
                if walk_from::<ANY, F>(bvh, form, &mut walkers[i], current) {
                    live &= !(1 << i);
                }
            }
        } else {
            let node = &nodes[current as usize];
            // Ray i's hit lanes in byte i, turned into lane l's rays in byte l.
            let mut lanes_of = [0u64; 4];
            let mut near = [f32::INFINITY; WIDTH];
            let mut hit = 0;
            let (planes, used) = F::planes(node);
            for i in bits(active) {
                let w = &walkers[i];
                let (mask, entry) = w.slab.enter(|p, l| planes[p][l], w.t_max);
                let mask = mask & used;
                hit |= mask;
                lanes_of[i / 8] |= u64::from(mask) << (8 * (i % 8));
                for (n, e) in near.iter_mut().zip(entry) {
                    *n = if e < *n { e } else { *n };
                }
            }
            if hit != 0 {
                let t = lanes_of.map(|x| transpose(x).to_le_bytes());
                let rays_of: [u32; WIDTH] =
                    std::array::from_fn(|l| u32::from_le_bytes([t[0][l], t[1][l], t[2][l], t[3][l]]));
                let lanes =
                    if hit & (hit - 1) == 0 || ANY { bits(hit).collect() } else { by_distance(hit, &near) };
                for &l in lanes[1..].iter().rev() {
                    stack.push((F::child(node, l), rays_of[l], bvh.entry(&near, l, lanes[lanes.len() - 1])));
                }
                (current, active) = (F::child(node, lanes[0]), rays_of[lanes[0]]);
                continue;
            }
        }
        // Next: the nearest pending child, with its rays still searching and not done
        // before it.
        loop {
            let Some((r, rays, t_enter)) = stack.pop() else { return };
            let mut m = rays & live;
            if !ANY {
                for i in bits(m) {
                    if t_enter > walkers[i].t_max {
                        m &= !(1 << i);
                    }
                }
            }
            if m != 0 {
                (current, active) = (r, m);
                break;
            }
        }
    }
}

/// The 8 × 8 bit matrix `x` (row `r` in byte `r`, column `c` in its bit `c`) transposed:
/// three rounds of swapping its off-diagonal 1 × 1, 2 × 2 and 4 × 4 blocks (Warren,
/// "Hacker's Delight", 7–3).
fn transpose(mut x: u64) -> u64 {
    let t = (x ^ (x >> 7)) & 0x00AA_00AA_00AA_00AA;
    x ^= t ^ (t << 7);
    let t = (x ^ (x >> 14)) & 0x0000_CCCC_0000_CCCC;
    x ^= t ^ (t << 14);
    let t = (x ^ (x >> 28)) & 0x0000_0000_F0F0_F0F0;
    x ^ t ^ (t << 28)
}

#[cfg(test)]
mod tests {
    #[test]
    fn transpose_swaps_rows_and_columns() {
        let mut x = 0x0123_4567_89AB_CDEFu64;
        for _ in 0..100 {
            let t = super::transpose(x);
            for (r, c) in (0..8).flat_map(|r| (0..8).map(move |c| (r, c))) {
                assert_eq!(x >> (8 * r + c) & 1, t >> (8 * c + r) & 1, "{x:#x} at ({r}, {c})");
            }
            x = x.wrapping_mul(0x5851_F42D_4C95_7F2D).wrapping_add(0x1405_7B7E_F767_814F);
        }
    }
}
