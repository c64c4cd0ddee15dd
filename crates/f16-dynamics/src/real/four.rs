//! [`with_four_lanes`]: the fastest [`Real`] of four lanes on this CPU,
//! chosen once per batch.

#[cfg(target_arch = "x86_64")]
use super::avx;
use super::{Lanes, Real};

/// An operation on four runs side by side, written once over any [`Real`]
/// of four lanes: [`with_four_lanes`] calls [`WithFourLanes::with`] with
/// the fastest such type this CPU has.
pub trait WithFourLanes {
    /// What the operation returns.
    type Output;
    /// The operation over `T` (`T::LANES == 4`).
    fn with<T: Real>(self) -> Self::Output;
}

/// Runs `op` over the fastest [`Real`] of four lanes on this CPU, chosen
/// once, here: on x86-64 with AVX2 a type whose operations are the AVX
/// instructions themselves (256-bit registers; compiled for AVX-512 where
/// the CPU has it, for its 32 registers), elsewhere [`Lanes`]`<4>` inside
/// [`pulp::Arch::dispatch`]. Lane by lane the bits are `f64`'s either way.
/// Keep the code `op` calls `#[inline(always)]`: out of line, it is not
/// compiled for the instructions chosen here.
#[inline]
pub fn with_four_lanes<Op: WithFourLanes>(op: Op) -> Op::Output {
    #[cfg(target_arch = "x86_64")]
    if let Some(v3) = pulp::x86::V3::try_new() {
        return match pulp::x86::V4::try_new() {
            Some(v4) => pulp::Simd::vectorize(v4, Four::<Op, avx::Avx4>::new(op)),
            None => pulp::Simd::vectorize(v3, Four::<Op, avx::Avx4>::new(op)),
        };
    }
    pulp::Arch::new().dispatch(Four::<Op, Lanes<4>>::new(op))
}

/// [`WithFourLanes`] over `T` as an operation for `pulp`.
struct Four<Op, T> {
    op: Op,
    _lanes: std::marker::PhantomData<fn() -> T>,
}

impl<Op, T> Four<Op, T> {
    #[inline(always)]
    fn new(op: Op) -> Self {
        Self {
            op,
            _lanes: std::marker::PhantomData,
        }
    }
}

impl<Op: WithFourLanes, T: Real> pulp::WithSimd for Four<Op, T> {
    type Output = Op::Output;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) -> Self::Output {
        debug_assert_eq!(T::LANES, 4);
        self.op.with::<T>()
    }
}
