//! The strength types a run can use ([`Numeric`], from `target_link`), and
//! the macros that turn one, and a population size, into types.

pub use target_link::Numeric;

/// Calls `$body` with `$S` bound to the strength type of `$numeric`.
#[macro_export]
macro_rules! with_numeric {
    ($numeric:expr, $S:ident => $body:expr) => {
        match $numeric {
            $crate::numeric::Numeric::I16f16 => {
                type $S = lcs_nostd::I16F16;
                $body
            }
            $crate::numeric::Numeric::I20f12 => {
                type $S = lcs_nostd::I20F12;
                $body
            }
            $crate::numeric::Numeric::F32 => {
                type $S = f32;
                $body
            }
            $crate::numeric::Numeric::F64 => {
                type $S = f64;
                $body
            }
        }
    };
}

/// Calls `$body` with `const $N: usize` bound to a supported population size,
/// or evaluates to `Err(PopulationError)` for any other size.
#[macro_export]
macro_rules! with_capacity {
    ($size:expr, $N:ident => $body:expr) => {
        match $size {
            64 => {
                const $N: usize = 64;
                Ok($body)
            }
            128 => {
                const $N: usize = 128;
                Ok($body)
            }
            256 => {
                const $N: usize = 256;
                Ok($body)
            }
            400 => {
                const $N: usize = 400;
                Ok($body)
            }
            800 => {
                const $N: usize = 800;
                Ok($body)
            }
            1600 => {
                const $N: usize = 1600;
                Ok($body)
            }
            2000 => {
                const $N: usize = 2000;
                Ok($body)
            }
            other => Err($crate::numeric::PopulationError(other)),
        }
    };
}

/// The population sizes the simulator is compiled for (capacities are const generics).
pub const POPULATION_SIZES: [usize; 7] = [64, 128, 256, 400, 800, 1600, 2000];

/// A population size the simulator was not compiled for.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[error("population size {0} is not supported; choose one of 64, 128, 256, 400, 800, 1600, 2000")]
pub struct PopulationError(pub usize);

#[cfg(test)]
mod tests {
    use super::*;
    use clap::ValueEnum;

    #[test]
    fn each_type_is_named_as_the_engine_names_it() {
        for &numeric in Numeric::value_variants() {
            let engine = with_numeric!(numeric, S => <S as lcs_nostd::Strength>::NAME);
            assert_eq!(numeric.name(), engine);
        }
    }
}
