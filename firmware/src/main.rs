//! The firmware: the control loop of the library (`twbr_firmware::run`) on a Cortex-M4F
//! (thumbv7em-none-eabihf, QEMU's mps2-an386), its output over semihosting, and SysTick
//! read around every control step.
//!
//! After the library's lines it writes two lines starting with `#`:
//!
//! ```text
//! # calibration 2000000 instructions 50000 ticks
//! # steps 500 ticks 301234 min 598 max 610
//! ```
//!
//! the SysTick ticks of a loop of a known number of instructions, and those of the control
//! steps (total, fewest and most of one step). Under QEMU's `-icount shift=0` virtual time
//! advances by one instruction at a time, so ticks convert to instructions through the
//! calibration; `cargo xtask firmware` does that. It exits 0 over semihosting when the loop
//! ran to its end, 1 on an error, a panic or a hard fault.
//!
//! Dependencies (this target only): `cortex-m` (SysTick, the critical section),
//! `cortex-m-rt` (reset handler, vector table, FPU enabled, `link.x` with `memory.x`),
//! `cortex-m-semihosting` (output and exit status), `panic-semihosting` (a panic's message
//! and a non-zero exit).

#![no_std]
#![no_main]

use core::fmt::Write;
use cortex_m::peripheral::{syst::SystClkSource, SYST};
use cortex_m_rt::{entry, exception, ExceptionFrame};
use cortex_m_semihosting::{debug, hio};
use panic_semihosting as _;
use twbr_firmware::StepTimer;

/// SysTick counts down from this 24-bit reload value.
const RELOAD: u32 = 0x00ff_ffff;

/// Iterations of the calibration loop (two instructions each).
const CALIBRATION: u32 = 1_000_000;

/// The SysTick ticks of each control step: their sum, fewest and most.
struct SysTickTimer {
    started: u32,
    total: u64,
    min: u32,
    max: u32,
}

/// Ticks between two readings of the down-counting SysTick (one wrap at most).
fn elapsed(start: u32, end: u32) -> u32 {
    start.wrapping_sub(end) & RELOAD
}

impl StepTimer for SysTickTimer {
    fn start(&mut self) {
        self.started = SYST::get_current();
    }
    fn stop(&mut self) {
        let d = elapsed(self.started, SYST::get_current());
        self.total += u64::from(d);
        self.min = self.min.min(d);
        self.max = self.max.max(d);
    }
}

/// The SysTick ticks of `2 * CALIBRATION` instructions (a `subs`/`bne` loop).
fn calibrate() -> u32 {
    let start = SYST::get_current();
    // SAFETY: a register-only countdown loop; it touches no memory and no stack.
    unsafe {
        core::arch::asm!(
            "2:",
            "subs {n}, #1",
            "bne 2b",
            n = inout(reg) CALIBRATION => _,
            options(nomem, nostack),
        );
    }
    elapsed(start, SYST::get_current())
}

#[entry]
fn main() -> ! {
    let ok = match hio::hstdout() {
        Ok(mut out) => run(&mut out),
        Err(()) => false,
    };
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {
        cortex_m::asm::wfi();
    }
}

/// Starts SysTick, calibrates, runs the loop and writes the timing; whether all went well.
fn run(out: &mut hio::HostStream) -> bool {
    let Some(mut core) = cortex_m::Peripherals::take() else {
        return false;
    };
    core.SYST.set_clock_source(SystClkSource::Core);
    core.SYST.set_reload(RELOAD);
    core.SYST.clear_current();
    core.SYST.enable_counter();
    let calibration = calibrate();
    let mut timer = SysTickTimer {
        started: 0,
        total: 0,
        min: u32::MAX,
        max: 0,
    };
    if let Err(e) = twbr_firmware::run(out, &mut timer) {
        let _ = writeln!(out, "error: {e}");
        return false;
    }
    writeln!(
        out,
        "# calibration {} instructions {calibration} ticks\n# steps {} ticks {} min {} max {}",
        2 * CALIBRATION,
        twbr_firmware::STEPS,
        timer.total,
        timer.min,
        timer.max
    )
    .is_ok()
}

/// A hard fault (a bad address, an undefined instruction) says so and exits non-zero
/// instead of spinning until the runner's time-out.
#[exception]
unsafe fn HardFault(frame: &ExceptionFrame) -> ! {
    if let Ok(mut err) = hio::hstderr() {
        let _ = writeln!(err, "hard fault at pc {:#010x}", frame.pc());
    }
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}
