//! `uart-echo-check`: the firmware's UART0 driver end to end. Builds the
//! uart-echo program (release), runs it on QEMU `mps2-an386` with UART0 on
//! a TCP socket, sends random bytes (never 0x04) in uneven chunks and checks
//! they come back identical, then sends 0x04 and checks that nothing more
//! comes back, that the firmware printed "echo done" and that QEMU exited 0.
//! QEMU is stopped on any failure.

use crate::error::{bail, Context, Result};
use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::process::{Child, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use target_link::firmware::{Build, M4F};
use target_link::qemu::{QemuCommand, Uart};
use target_link::run;
use target_link::toolchain::Toolchain;

/// The byte that ends the echo.
const END_OF_ECHO: u8 = 0x04;

/// SplitMix64: a small seeded generator for the payload and the chunks.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A number in `low..=high`.
    fn between(&mut self, low: usize, high: usize) -> usize {
        low + (self.next() % (high - low + 1) as u64) as usize
    }
}

/// `count` random bytes, none of them [`END_OF_ECHO`].
fn payload(rng: &mut Rng, count: usize) -> Vec<u8> {
    (0..count)
        .map(|_| loop {
            let byte = rng.next() as u8;
            if byte != END_OF_ECHO {
                break byte;
            }
        })
        .collect()
}

/// QEMU, stopped when dropped; its stdout and stderr collected.
struct Running {
    child: Option<Child>,
    output: Arc<Mutex<Vec<u8>>>,
    /// The threads that read QEMU's stdout and stderr.
    readers: Vec<std::thread::JoinHandle<()>>,
}

impl Running {
    fn output(&self) -> String {
        String::from_utf8_lossy(&self.output.lock().expect("not poisoned")).into_owned()
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        if let Some(mut child) = self.child.take() {
            run::stop(&mut child);
        }
    }
}

/// Starts QEMU with UART0 on a TCP server that waits for us, and waits
/// until it listens. A port found free can be taken before QEMU binds it:
/// three tries.
fn start(elf: &std::path::Path) -> Result<(Running, u16)> {
    for attempt in 1..=3 {
        let port = TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .context(|| "cannot find a free port".into())?
            .port();
        let qemu = QemuCommand {
            uart: Uart::Tcp { port, wait: true },
            ..run::for_elf(elf)?
        };
        let mut child = run::start(
            qemu.command()
                .stdin(Stdio::null())
                .stdout(Stdio::piped())
                .stderr(Stdio::piped()),
        )?;
        let output = Arc::new(Mutex::new(Vec::new()));
        let mut readers = Vec::new();
        for mut pipe in [
            Box::new(child.stdout.take().expect("piped")) as Box<dyn Read + Send>,
            Box::new(child.stderr.take().expect("piped")),
        ] {
            let output = Arc::clone(&output);
            readers.push(std::thread::spawn(move || {
                let mut buf = [0u8; 256];
                while let Ok(n @ 1..) = pipe.read(&mut buf) {
                    output
                        .lock()
                        .expect("not poisoned")
                        .extend_from_slice(&buf[..n]);
                }
            }));
        }
        let mut running = Running {
            child: Some(child),
            output,
            readers,
        };
        // wait=on: QEMU says it is waiting before it starts the machine.
        let deadline = Instant::now() + Duration::from_secs(5);
        while Instant::now() < deadline {
            if running.output().contains("waiting for connection") {
                return Ok((running, port));
            }
            let exited = running
                .child
                .as_mut()
                .is_some_and(|c| matches!(c.try_wait(), Ok(Some(_))));
            if exited {
                break;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        eprintln!(
            "qemu did not listen on port {port} (attempt {attempt}):\n{}",
            running.output()
        );
        drop(running);
    }
    bail!("qemu never listened")
}

/// The echo over the socket; returns the time the echo took and the time
/// from 0x04 to the socket's close.
fn exchange(port: u16, payload: &[u8], rng: &mut Rng) -> Result<(Duration, Duration)> {
    let mut socket = TcpStream::connect(("127.0.0.1", port))
        .context(|| format!("cannot connect to QEMU's UART on port {port}"))?;
    socket
        .set_nodelay(true)
        .and_then(|_| socket.set_read_timeout(Some(Duration::from_secs(20))))
        .context(|| "cannot set up the socket".into())?;
    let begin = Instant::now();
    let mut received = Vec::new();
    let mut sent = 0;
    let mut buf = [0u8; 4096];
    // Uneven chunks, reading back as we go.
    while sent < payload.len() {
        let end = (sent + rng.between(1, 64)).min(payload.len());
        socket
            .write_all(&payload[sent..end])
            .context(|| "cannot send to the UART".into())?;
        sent = end;
        while received.len() < sent {
            let n = socket
                .read(&mut buf)
                .context(|| format!("no echo after {} of {sent} bytes", received.len()))?;
            if n == 0 {
                bail!("UART closed after {} of {sent} bytes", received.len());
            }
            received.extend_from_slice(&buf[..n]);
        }
    }
    let echoed = begin.elapsed();
    if received != payload {
        let first = received
            .iter()
            .zip(payload)
            .position(|(a, b)| a != b)
            .unwrap_or(payload.len().min(received.len()));
        bail!(
            "echo differs at byte {first}: got {:#04x?}, sent {:#04x}",
            received.get(first),
            payload[first]
        );
    }
    socket
        .write_all(&[END_OF_ECHO])
        .context(|| "cannot send 0x04".into())?;
    // The firmware exits; QEMU then closes the socket. Nothing more may come back.
    let mut extra = Vec::new();
    socket
        .read_to_end(&mut extra)
        .context(|| "the UART did not close after 0x04".into())?;
    if !extra.is_empty() {
        bail!(
            "{} unexpected bytes after 0x04: {:02x?}",
            extra.len(),
            &extra[..extra.len().min(16)]
        );
    }
    Ok((echoed, begin.elapsed() - echoed))
}

/// `uart-echo-check`.
pub fn check(bytes: usize, seed: Option<u64>) -> Result<i32> {
    let toolchain = Toolchain::detect()?;
    let seed = seed.unwrap_or_else(|| {
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(1, |d| d.subsec_nanos().into())
    });
    let build = Build {
        release: true,
        bins: vec!["uart-echo"],
        ..Build::new(M4F)
    };
    build.run(&toolchain, &[])?;
    let start_time = Instant::now();
    let (mut running, port) = start(&build.elf("uart-echo"))?;
    println!("echo check: {bytes} random bytes (seed {seed}) over 127.0.0.1:{port}");
    let mut rng = Rng(seed);
    let payload = payload(&mut rng, bytes);
    let (echoed, closed) = match exchange(port, &payload, &mut rng) {
        Ok(times) => times,
        Err(e) => bail!("{e}\nqemu:\n{}", running.output()),
    };
    println!(
        "echoed {bytes} bytes identically in {} ms, closed {} ms after 0x04",
        echoed.as_millis(),
        closed.as_millis()
    );
    let mut child = running.child.take().expect("running");
    let status = run::wait(
        &mut child,
        Some(Duration::from_secs(60)),
        &build.elf("uart-echo"),
    )?;
    // QEMU has exited: the readers see the pipes' ends.
    for reader in running.readers.drain(..) {
        let _ = reader.join();
    }
    let output = running.output();
    for line in output.lines() {
        println!("qemu: {line}");
    }
    if !status.success() {
        bail!("qemu exited with {status}");
    }
    if !output.lines().any(|l| l.trim_end() == "echo done") {
        bail!("no 'echo done'");
    }
    println!("uart echo check ok ({} s)", start_time.elapsed().as_secs());
    Ok(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_payload_never_holds_the_end_byte_and_repeats_with_its_seed() {
        let a = payload(&mut Rng(7), 5000);
        assert_eq!(a.len(), 5000);
        assert!(!a.contains(&END_OF_ECHO));
        assert_eq!(a, payload(&mut Rng(7), 5000));
        assert_ne!(a, payload(&mut Rng(8), 5000));
        let mut rng = Rng(1);
        assert!((0..1000).all(|_| (1..=64).contains(&rng.between(1, 64))));
    }
}
