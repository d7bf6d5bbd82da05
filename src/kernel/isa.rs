//! The instruction set the passes' inner loops are compiled for, chosen when the program runs.
//!
//! A portable build of x86-64 may use only SSE2: two-operand instructions and sixteen vector
//! registers, so that much of a pass is copying registers and spilling them to the stack. The
//! loops of the pair and element passes are therefore compiled twice, once for the baseline and
//! once with AVX2 (and the bit-manipulation extensions of the same processors), and
//! [`Isa::best`] picks the second where the processor has it.
//!
//! Both give the same bits. Fused multiply-add is left out on purpose: it rounds a*b + c once
//! instead of twice and would change results; Rust never fuses a multiply and an add unless
//! asked (`mul_add`), and with the feature off the compiler cannot emit one. Every other
//! instruction the wider set brings (three-operand forms of the same IEEE operations, wider
//! loads, shuffles, integer bit operations) computes what the baseline computes.
//! `tests/determinism.rs` runs a scene with every effect and the ledger on both and compares
//! every bit of the state and the ledger.

/// An instruction set the passes can run with.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Isa {
    /// What every processor of the target has (SSE2 on x86-64).
    #[default]
    Baseline,
    /// x86-64 with AVX2, BMI1/2, LZCNT and POPCNT, without FMA.
    Avx2,
}

impl Isa {
    /// The widest set this processor runs.
    pub fn best() -> Isa {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("bmi1")
                && std::arch::is_x86_feature_detected!("bmi2")
                && std::arch::is_x86_feature_detected!("lzcnt")
                && std::arch::is_x86_feature_detected!("popcnt")
            {
                return Isa::Avx2;
            }
        }
        Isa::Baseline
    }

    /// Whether this processor runs `self`.
    pub fn available(self) -> bool {
        self == Isa::Baseline || Isa::best() == Isa::Avx2
    }

    /// The set's name, as the benchmark prints it.
    pub fn name(self) -> &'static str {
        match self {
            Isa::Baseline => "baseline",
            Isa::Avx2 => "avx2",
        }
    }

    /// Runs `f`, an inner loop, compiled for this set. `f` must be an `#[inline(always)]`
    /// closure: it is inlined into a function compiled for the set, and its code is the set's
    /// only where it is inlined. A set the processor lacks runs the baseline.
    #[inline(always)]
    pub fn run<R>(self, f: impl FnOnce() -> R) -> R {
        #[cfg(target_arch = "x86_64")]
        if self == Isa::Avx2 && Isa::best() == Isa::Avx2 {
            // SAFETY: the processor has every feature `avx2` enables (checked just above;
            // std caches the detection).
            return unsafe { avx2(f) };
        }
        f()
    }
}

/// `f` compiled with AVX2 (see [`Isa::run`]).
///
/// # Safety
/// The processor must have AVX2, BMI1, BMI2, LZCNT and POPCNT.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,avx2,bmi1,bmi2,lzcnt,popcnt")]
unsafe fn avx2<R>(f: impl FnOnce() -> R) -> R {
    f()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_baseline_is_always_available_and_run_returns_what_the_loop_computes() {
        assert!(Isa::Baseline.available());
        for isa in [Isa::Baseline, Isa::Avx2] {
            let v: Vec<f64> = (0..100).map(|k| k as f64 * 0.1).collect();
            let s = isa.run(
                #[inline(always)]
                || v.iter().map(|x| x * x + 1.0 / (1.0 + x)).sum::<f64>(),
            );
            let t: f64 = v.iter().map(|x| x * x + 1.0 / (1.0 + x)).sum();
            assert_eq!(s.to_bits(), t.to_bits());
        }
    }
}
