//! The streaming kernels compiled twice: for x86_64's baseline (SSE2) and with AVX's 256-bit
//! registers, the one chosen by the CPU at each call (issue 26).
//!
//! Both compile the same Rust: each lane of a vector operation rounds as the scalar operation
//! would, and neither uses a fused multiply-add (FMA is not enabled, and Rust never contracts a
//! product and a sum on its own), so the two give the same bits on every input; each kernel's
//! tests run both twins against the same reference (`twins!`). Only the width of the registers
//! differs: AVX halves the instructions of the loops that stream the track's vectors (the Newmark
//! load's lane groups, the predictors, the corrector, the columns of A⁻¹ added under the axles).
//! The chunked solve has a twin of its own (`banded::chunked`), whose AVX side keeps its four
//! chunks in one 256-bit register instead of two 128-bit ones.
//!
//! The CPU's features are read through `is_x86_feature_detected!`, which caches them in the
//! standard library once per process.

/// Whether this CPU runs the AVX twins.
#[inline(always)]
pub fn present() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Defines the method `$name` as the `#[inline(always)]` method `$any` of the same receiver and
/// arguments, compiled with AVX in the method `$avx` (on x86_64 only) where the CPU has it, and
/// as the target's baseline otherwise. The receiver is written `[&] self` or `[&mut] self`.
macro_rules! avx_twin {
    (
        $(#[$doc:meta])*
        $vis:vis fn $name:ident / $avx:ident => $any:ident
            ([&$($mut:ident)?] $self:ident $(, $arg:ident : $ty:ty)* $(,)?) $(-> $ret:ty)?
    ) => {
        $(#[$doc])*
        $vis fn $name(&$($mut)? $self $(, $arg: $ty)*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            if $crate::model::numerics::avx::present() {
                // SAFETY: the CPU has AVX, the only feature `$avx` is compiled with.
                return unsafe { $self.$avx($($arg),*) };
            }
            $self.$any($($arg),*)
        }

        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx")]
        fn $avx(&$($mut)? $self $(, $arg: $ty)*) $(-> $ret)? {
            $self.$any($($arg),*)
        }
    };
}
pub(crate) use avx_twin;

/// The results of a kernel's twins, each labelled: `$baseline`, then `$avx` where the CPU has AVX
/// (an expression that calls the AVX twin; it is not compiled elsewhere than on x86_64).
#[cfg(test)]
macro_rules! twins {
    ($baseline:expr, $avx:expr) => {{
        #[allow(unused_mut)]
        let mut results = vec![("baseline", $baseline)];
        #[cfg(target_arch = "x86_64")]
        if $crate::model::numerics::avx::present() {
            // SAFETY: the CPU has AVX.
            results.push(("AVX", unsafe { $avx }));
        }
        results
    }};
}
#[cfg(test)]
pub(crate) use twins;
