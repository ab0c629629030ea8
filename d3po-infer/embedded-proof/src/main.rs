//! Bare-metal proof that d3po-infer runs on Cortex-M (M4F, M7, M3 soft-float
//! under QEMU; see run.sh): evaluates the embedded models ([`cases`]) and
//! prints, over semihosting, the result lines the host must match bit for bit
//! and one `budget` line per call (instructions, painted peak stack). With
//! feature `footprint` only load + one `act_with` (what `.text` is budgeted on).
#![no_std]
#![no_main]

mod cases;
mod cost;

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hio};
use panic_halt as _;

#[entry]
fn main() -> ! {
    // A constant condition: the branch not taken is not linked.
    let ok = if cfg!(feature = "footprint") {
        hio::hstdout().is_ok_and(|mut out| cases::footprint(&mut out).is_ok())
    } else {
        match (hio::hstdout(), cost::Board::new()) {
            (Ok(mut out), Some(mut board)) => cases::run(&mut out, &mut board).is_ok(),
            _ => false,
        }
    };
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    // Not reached under QEMU (semihosting exit ends it); on a board, sleep.
    loop {
        cortex_m::asm::wfi();
    }
}
