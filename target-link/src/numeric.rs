//! The strength types a run can use, chosen on the command line, and the
//! names `lcs-nostd` gives them (`Strength::NAME`; host-sim's tests hold
//! the two to each other, so this crate need not build the engine).

use clap::ValueEnum;

/// A strength type of `lcs-nostd`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Numeric {
    /// Q16.16 fixed point: range +-32768, resolution 1.5e-5 (the target default).
    I16f16,
    /// Q20.12 fixed point: range +-524288, resolution 2.4e-4.
    I20f12,
    /// IEEE single precision.
    F32,
    /// IEEE double precision.
    F64,
}

impl Numeric {
    /// The name `lcs-nostd` reports for this type.
    pub fn name(self) -> &'static str {
        match self {
            Numeric::I16f16 => "i16f16",
            Numeric::I20f12 => "i20f12",
            Numeric::F32 => "f32",
            Numeric::F64 => "f64",
        }
    }

    /// The type whose [`Numeric::name`] is `name` (as rules files and
    /// devices report it).
    pub fn named(name: &str) -> Option<Numeric> {
        Numeric::value_variants()
            .iter()
            .copied()
            .find(|n| n.name() == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_read_back_and_match_the_command_line() {
        for &numeric in Numeric::value_variants() {
            assert_eq!(Numeric::named(numeric.name()), Some(numeric));
            let flag = numeric.to_possible_value().unwrap();
            assert_eq!(flag.get_name(), numeric.name(), "--numeric takes the name");
        }
        assert_eq!(Numeric::named("i8"), None);
    }
}
