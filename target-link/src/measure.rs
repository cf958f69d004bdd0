//! The `measure` program's output, read: `measure NAME TICKS` lines, SysTick
//! ticks turned into instructions by the one formula here
//! ([`instructions`]), and the nop calibration that checks it on the spot.
//!
//! QEMU with `-icount shift=6,align=off,sleep=off` advances its virtual
//! clock 2^6 = 64 ns per instruction, and SysTick counts the board's core
//! clock, one tick per `1e9 / core_clock_hz` ns (40 ns on `mps2-an386` at
//! 25 MHz, 62.5 ns on `microbit` at 16 MHz; the clock comes from the ELF's
//! board note). So instructions = ticks * ns_per_tick / 64. QEMU counts
//! instructions, not cycles: a load, a division or a soft-float call's
//! instructions each count one.

/// The measure program's output could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ReadingError {
    /// A `measure` line without a name and a whole number.
    #[error("malformed measure line {0:?}")]
    Malformed(String),
    /// The nop readings are missing.
    #[error("no calibration (nop1000, nop2000) in the output")]
    NoCalibration,
}

/// `-icount shift=`: every instruction takes 2^shift ns of virtual time.
pub const ICOUNT_SHIFT: u32 = 6;

/// Virtual nanoseconds per instruction under `-icount shift=ICOUNT_SHIFT`.
pub fn ns_per_instruction() -> f64 {
    f64::from(1u32 << ICOUNT_SHIFT)
}

/// Nanoseconds per SysTick tick on a core clocked at `core_clock_hz`.
pub fn ns_per_tick(core_clock_hz: u64) -> f64 {
    1e9 / core_clock_hz as f64
}

/// The formula: instructions executed in `ticks` SysTick ticks of
/// `ns_per_tick` ns each, under `-icount shift=ICOUNT_SHIFT`.
pub fn instructions(ticks: f64, ns_per_tick: f64) -> f64 {
    ticks * ns_per_tick / ns_per_instruction()
}

/// [`instructions`], rounded to the nearest whole instruction (halves up).
pub fn whole_instructions(ticks: u64, ns_per_tick: f64) -> u64 {
    (instructions(ticks as f64, ns_per_tick) + 0.5).floor() as u64
}

/// The `measure NAME VALUE` readings of one run, in their order, and the
/// firmware's other lines.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Readings {
    /// (name, ticks or count).
    pub values: Vec<(String, u64)>,
    /// Every line that is not a reading.
    pub other: Vec<String>,
}

impl Readings {
    /// Splits a run's output: `measure NAME VALUE` lines are readings (a
    /// malformed one is an error), the rest is kept as it is.
    pub fn parse(output: &str) -> Result<Self, ReadingError> {
        let mut readings = Readings::default();
        for line in output.lines() {
            let mut fields = line.split_whitespace();
            if fields.next() != Some("measure") {
                readings.other.push(line.to_string());
                continue;
            }
            let malformed = || ReadingError::Malformed(line.to_string());
            let (Some(name), Some(value), None) = (fields.next(), fields.next(), fields.next())
            else {
                return Err(malformed());
            };
            let value = value.parse::<u64>().map_err(|_| malformed())?;
            readings.values.push((name.to_string(), value));
        }
        Ok(readings)
    }

    /// The reading called `name` (the last one, if repeated).
    pub fn get(&self, name: &str) -> Option<u64> {
        self.values
            .iter()
            .rev()
            .find(|(n, _)| n == name)
            .map(|&(_, v)| v)
    }

    /// The calibration: `nop2000 - nop1000` ticks must come out as 1000
    /// instructions (within one).
    pub fn calibration(&self, ns_per_tick: f64) -> Result<Calibration, ReadingError> {
        let (Some(one), Some(two)) = (self.get("nop1000"), self.get("nop2000")) else {
            return Err(ReadingError::NoCalibration);
        };
        let ticks = two as f64 - one as f64;
        let instructions = instructions(ticks, ns_per_tick);
        Ok(Calibration {
            ticks: two as i64 - one as i64,
            instructions,
            ok: instructions > 999.0 && instructions < 1001.0,
        })
    }

    /// The mean instructions of the figure `name` (its `NAME.mean` reading).
    pub fn mean_instructions(&self, name: &str, ns_per_tick: f64) -> Option<u64> {
        self.get(&format!("{name}.mean"))
            .map(|ticks| whole_instructions(ticks, ns_per_tick))
    }

    /// The readings as the report shows them: counts as they are, ticks with
    /// their instructions, then the calibration line.
    pub fn report(&self, ns_per_tick: f64) -> Result<(String, bool), ReadingError> {
        let mut text = String::new();
        for (name, value) in &self.values {
            if name.ends_with(".count") {
                text.push_str(&format!("  {name:<24} {value:>8}\n"));
            } else {
                text.push_str(&format!(
                    "  {name:<24} {value:>9} ticks {:>9} instructions\n",
                    whole_instructions(*value, ns_per_tick)
                ));
            }
        }
        let calibration = self.calibration(ns_per_tick)?;
        text.push_str(&format!(
            "  calibration: nop2000 - nop1000 = {} ticks = {:.1} instructions (want 1000): {}\n",
            calibration.ticks,
            calibration.instructions,
            if calibration.ok { "ok" } else { "FAIL" }
        ));
        Ok((text, calibration.ok))
    }
}

/// The nop calibration of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    /// Ticks of 1000 nops.
    pub ticks: i64,
    /// Those ticks as instructions.
    pub instructions: f64,
    /// Whether that is 1000 within one.
    pub ok: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    const MPS2: f64 = 40.0;

    #[test]
    fn one_tick_is_a_clock_period() {
        assert_eq!(ns_per_tick(25_000_000), 40.0);
        assert_eq!(ns_per_tick(16_000_000), 62.5);
        assert_eq!(ns_per_instruction(), 64.0);
    }

    #[test]
    fn ticks_become_instructions() {
        // mps2-an386: ticks * 40 / 64.
        assert_eq!(instructions(1600.0, MPS2), 1000.0);
        assert_eq!(whole_instructions(1601, MPS2), 1001); // 1000.625
        assert_eq!(whole_instructions(3360, MPS2), 2100);
        assert_eq!(whole_instructions(170_066, MPS2), 106_291); // 106291.25
                                                                // microbit: ticks * 62.5 / 64.
        assert_eq!(whole_instructions(1024, 62.5), 1000);
        assert_eq!(whole_instructions(12_653, 62.5), 12_356); // 12356.4
                                                              // Halves round up, as awk's int(x + 0.5) did.
        assert_eq!(whole_instructions(4, 40.0), 3); // 2.5
        assert_eq!(whole_instructions(0, 40.0), 0);
    }

    const OUTPUT: &str = "\
firmware-stub ok: i16f16 64 classifiers, 6000 learning steps, exploit 84/100, rules 8c071674
measure empty 2
measure nop1000 1601
measure nop2000 3201
measure exploit.count 32
measure exploit.mean 3360
measure learn.mean 7280
stack used 6028 of 6936 bytes
";

    #[test]
    fn readings_and_other_lines_are_told_apart() {
        let readings = Readings::parse(OUTPUT).unwrap();
        assert_eq!(readings.values.len(), 6);
        assert_eq!(readings.get("exploit.count"), Some(32));
        assert_eq!(readings.get("missing"), None);
        assert_eq!(readings.other.len(), 2);
        assert!(readings.other[0].starts_with("firmware-stub ok"));
        assert_eq!(readings.mean_instructions("learn", MPS2), Some(4550));
        assert_eq!(readings.mean_instructions("hierarchy-learn", MPS2), None);
    }

    #[test]
    fn malformed_readings_are_errors() {
        assert_eq!(
            Readings::parse("measure nop1000"),
            Err(ReadingError::Malformed("measure nop1000".into()))
        );
        assert!(Readings::parse("measure nop1000 12 13").is_err());
        assert!(Readings::parse("measure nop1000 -3").is_err());
        // "measured" is not a reading.
        assert_eq!(Readings::parse("measured 3").unwrap().other.len(), 1);
    }

    #[test]
    fn the_calibration_checks_the_formula() {
        let readings = Readings::parse(OUTPUT).unwrap();
        let calibration = readings.calibration(MPS2).unwrap();
        assert_eq!(calibration.ticks, 1600);
        assert!(calibration.ok);
        // The same ticks read with the micro:bit's clock are 1562.5 instructions.
        assert!(!readings.calibration(62.5).unwrap().ok);
        assert_eq!(
            Readings::parse("measure nop1000 1601")
                .unwrap()
                .calibration(MPS2),
            Err(ReadingError::NoCalibration)
        );
    }

    #[test]
    fn the_report_keeps_the_script_layout() {
        let (text, ok) = Readings::parse(OUTPUT).unwrap().report(MPS2).unwrap();
        assert!(ok);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines[0],
            "  empty                            2 ticks         1 instructions"
        );
        assert_eq!(lines[3], "  exploit.count                  32");
        assert_eq!(
            lines[6],
            "  calibration: nop2000 - nop1000 = 1600 ticks = 1000.0 instructions (want 1000): ok"
        );
    }
}
