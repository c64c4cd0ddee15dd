//! [`with_four_lanes`] and [`with_widest_lanes`]: the fastest [`Real`] of
//! four lanes, or of the most lanes, on this CPU, chosen once per batch.

use super::{Lanes, Real};
#[cfg(target_arch = "x86_64")]
use super::{avx, avx512};

/// An operation on `W` runs side by side, written once over any [`Real`]
/// of `W` lanes: [`with_four_lanes`] and [`with_widest_lanes`] call
/// [`WithLanes::with`] with the fastest such type this CPU has.
pub trait WithLanes {
    /// What the operation returns.
    type Output;
    /// The operation over `T`, whose values hold `W` runs
    /// (`T::LANES == W`).
    fn with<T: Real, const W: usize>(self) -> Self::Output;
}

/// Runs `op` over the fastest [`Real`] of four lanes on this CPU, chosen
/// once, here: on x86-64 with AVX2 a type whose operations are the AVX
/// instructions themselves (256-bit registers; compiled for AVX-512 where
/// the CPU has it, for its 32 registers), elsewhere [`Lanes`]`<4>` inside
/// [`pulp::Arch::dispatch`]. Lane by lane the bits are `f64`'s either way.
/// Keep the code `op` calls `#[inline(always)]`: out of line, it is not
/// compiled for the instructions chosen here.
#[inline]
pub fn with_four_lanes<Op: WithLanes>(op: Op) -> Op::Output {
    #[cfg(target_arch = "x86_64")]
    if let Some(v3) = pulp::x86::V3::try_new() {
        return match pulp::x86::V4::try_new() {
            Some(v4) => pulp::Simd::vectorize(v4, Width::<Op, avx::Avx4, 4>::new(op)),
            None => pulp::Simd::vectorize(v3, Width::<Op, avx::Avx4, 4>::new(op)),
        };
    }
    pulp::Arch::new().dispatch(Width::<Op, Lanes<4>, 4>::new(op))
}

/// Runs `op` over the [`Real`] of the most lanes this CPU computes in one
/// instruction, chosen once, here: eight lanes in one 512-bit register
/// where the CPU has AVX-512, else [`with_four_lanes`]'s four. The width is
/// [`widest_lanes`]. Lane by lane the bits are `f64`'s, whichever it is.
#[inline]
pub fn with_widest_lanes<Op: WithLanes>(op: Op) -> Op::Output {
    #[cfg(target_arch = "x86_64")]
    if let Some(v4) = pulp::x86::V4::try_new() {
        return pulp::Simd::vectorize(v4, Width::<Op, avx512::Avx8, 8>::new(op));
    }
    with_four_lanes(op)
}

/// How many lanes [`with_widest_lanes`] gives on this CPU: 8 with AVX-512,
/// else 4.
#[must_use]
pub fn widest_lanes() -> usize {
    #[cfg(target_arch = "x86_64")]
    if pulp::x86::V4::try_new().is_some() {
        return 8;
    }
    4
}

/// [`WithLanes`] over `T` of `W` lanes as an operation for `pulp`.
struct Width<Op, T, const W: usize> {
    op: Op,
    _lanes: std::marker::PhantomData<fn() -> T>,
}

impl<Op, T, const W: usize> Width<Op, T, W> {
    #[inline(always)]
    fn new(op: Op) -> Self {
        Self {
            op,
            _lanes: std::marker::PhantomData,
        }
    }
}

impl<Op: WithLanes, T: Real, const W: usize> pulp::WithSimd for Width<Op, T, W> {
    type Output = Op::Output;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) -> Self::Output {
        const { assert!(T::LANES == W, "a width of the type's lanes") };
        self.op.with::<T, W>()
    }
}
