//! The cost of one call on the board: instructions and peak stack.
//!
//! Instructions: QEMU does not model cycles (DWT->CYCCNT reads 0), but with
//! `-icount shift=0` every instruction advances virtual time by 1 ns, so the
//! SysTick counter (core clock) counts instructions. The ratio differs per
//! board (25 MHz on mps2: 40 per tick), so it is calibrated against
//! `cortex_m::asm::delay`, a loop of known length. Resolution: one tick.
//!
//! Stack: the RAM below the stack pointer is painted with a pattern before the
//! call; the lowest word no longer holding it is the call's deepest reach.
//! This module is the firmware's only `unsafe`: reading and writing that RAM.

use core::fmt::Write;
use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_semihosting::hio::{self, HostStream};

/// Painted depth below the caller's frame: more than any call here needs.
const PAINT_BYTES: usize = 16 * 1024;
const PAINT: u32 = 0xC0DE_5EED;
/// `delay(n)` runs n + 1 iterations of the 2-instruction `subs; bne` loop.
const DELAY_ITERATIONS: u32 = 1_000_000;
const CALIBRATION_INSTRUCTIONS: u32 = 2 * (DELAY_ITERATIONS + 1);
/// SysTick is a 24-bit down-counter.
const RELOAD: u32 = 0x00FF_FFFF;

unsafe extern "C" {
    /// End of .bss/.data (cortex-m-rt's link.x): the stack must stay above.
    static __sheap: u32;
}

pub struct Board {
    out: HostStream,
    /// SysTick ticks of `CALIBRATION_INSTRUCTIONS` instructions.
    calibration_ticks: u32,
    /// Ticks and stack bytes of measuring an empty call (subtracted).
    overhead: (u32, usize),
}

impl Board {
    /// Starts SysTick (free-running, no interrupt) and calibrates it; `None`
    /// if the peripherals were taken, the counter does not run, or there is no
    /// semihosting console.
    pub fn new() -> Option<Self> {
        let mut syst = cortex_m::Peripherals::take()?.SYST;
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(RELOAD);
        syst.clear_current();
        syst.enable_counter();
        let mut board = Board {
            out: hio::hstdout().ok()?,
            calibration_ticks: 0,
            overhead: (0, 0),
        };
        board.calibration_ticks = board.cost(|| cortex_m::asm::delay(DELAY_ITERATIONS)).1.0;
        board.overhead = board.cost(|| ()).1;
        let _ = writeln!(
            board.out,
            "calibration {CALIBRATION_INSTRUCTIONS} instructions = {} ticks; empty call {} ticks, {} bytes",
            board.calibration_ticks, board.overhead.0, board.overhead.1
        );
        (board.calibration_ticks > 0).then_some(board)
    }

    /// Runs `f` with the stack painted and SysTick read around it: (result,
    /// (ticks, stack bytes)).
    #[inline(always)]
    fn cost<R>(&mut self, f: impl FnOnce() -> R) -> (R, (u32, usize)) {
        let sp = cortex_m::register::msp::read() as usize;
        let floor = core::ptr::addr_of!(__sheap) as usize;
        let bottom = sp
            .saturating_sub(PAINT_BYTES)
            .max(floor)
            .next_multiple_of(4);
        let words = (sp - bottom) / 4;
        for k in 0..words {
            // SAFETY: [bottom, sp) lies in RAM below this frame and above
            // .bss: no object lives there (one thread, no interrupts enabled,
            // no heap), so writing it cannot disturb anything.
            unsafe { core::ptr::write_volatile((bottom as *mut u32).add(k), PAINT) };
        }
        let start = SYST::get_current();
        let r = call_out_of_line(f);
        let end = SYST::get_current();
        let untouched = (0..words)
            // SAFETY: same region as above, only read back.
            .take_while(
                |&k| unsafe { core::ptr::read_volatile((bottom as *const u32).add(k)) } == PAINT,
            )
            .count();
        let ticks = start.wrapping_sub(end) & RELOAD;
        (r, (ticks, (words - untouched) * 4))
    }
}

/// Its frame lies below the painted line, so `f`'s inlined body is counted.
#[inline(never)]
fn call_out_of_line<R>(f: impl FnOnce() -> R) -> R {
    f()
}

impl crate::cases::Probe for Board {
    fn measure<R>(&mut self, model: &str, call: &str, f: impl FnOnce() -> R) -> R {
        let (r, (ticks, stack)) = self.cost(f);
        let ticks = ticks.saturating_sub(self.overhead.0) as u64;
        let instructions = ticks * CALIBRATION_INSTRUCTIONS as u64 / self.calibration_ticks as u64;
        let stack = stack.saturating_sub(self.overhead.1);
        let _ = writeln!(
            self.out,
            "budget {model} {call} instructions {instructions} stack {stack}"
        );
        r
    }
}
