//! The forager on an STM32F411 "Black Pill" (Cortex-M4F, 100 MHz, 512 KiB flash, 128 KiB
//! RAM): SysTick interrupts every millisecond and counts the time; the main loop sleeps
//! (`wfi`) and runs one `Program::tick` every 100 ms, the tick the program was checked with.
//! Wiring (all inputs active low, pull-ups on):
//!
//! | signal | pin | signal | pin |
//! |---|---|---|---|
//! | `ir_front` | PB12 | left track PWM (TIM3 CH1) | PA6 |
//! | `ir_left` | PB13 | right track PWM (TIM3 CH2) | PA7 |
//! | `ir_right` | PB14 | left / right direction | PB8 / PB9 |
//! | `bump_front` | PB0 | gripper servo (TIM2 CH1) | PA0 |
//! | `bump_rear` | PB1 | turret servo (TIM2 CH2) | PA1 |
//! | `in_gripper` | PB4 | beacon | PC13 (the board's LED) |
//! | `holding` | PB5 | | |

#![no_std]
#![no_main]
#![forbid(unsafe_code)]

mod board;

use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{entry, exception};
use forager_firmware::{Params, Program};
use stm32f4xx_hal::{pac, prelude::*};

/// The program's tick, ms (`mindartc check` proved its bounds for this period).
const TICK_MS: u32 = 100;

/// Milliseconds since reset, counted by SysTick.
static MILLIS: AtomicU32 = AtomicU32::new(0);

#[exception]
fn SysTick() {
    MILLIS.fetch_add(1, Ordering::Relaxed);
}

#[entry]
fn main() -> ! {
    let (Some(dp), Some(cp)) = (pac::Peripherals::take(), cortex_m::Peripherals::take()) else {
        // Taken twice: cannot happen at reset.
        loop {
            cortex_m::asm::wfi();
        }
    };
    let rcc = dp.RCC.constrain();
    let clocks = rcc.cfgr.use_hse(25.MHz()).sysclk(100.MHz()).freeze();

    let gpioa = dp.GPIOA.split();
    let gpiob = dp.GPIOB.split();
    let gpioc = dp.GPIOC.split();
    let inputs = [
        gpiob.pb12.into_pull_up_input().erase(),
        gpiob.pb13.into_pull_up_input().erase(),
        gpiob.pb14.into_pull_up_input().erase(),
        gpiob.pb0.into_pull_up_input().erase(),
        gpiob.pb1.into_pull_up_input().erase(),
        gpiob.pb4.into_pull_up_input().erase(),
        gpiob.pb5.into_pull_up_input().erase(),
    ];
    // Tracks: 20 kHz PWM. Servos: 50 Hz.
    let (_tracks, (l, r, ..)) = dp.TIM3.pwm_hz(20.kHz(), &clocks);
    let mut left = l.with(gpioa.pa6).erase();
    let mut right = r.with(gpioa.pa7).erase();
    left.enable();
    right.enable();
    let (_servos, (g, t, ..)) = dp.TIM2.pwm_hz(50.Hz(), &clocks);
    let mut gripper = g.with(gpioa.pa0).erase();
    let mut turret = t.with(gpioa.pa1).erase();
    gripper.enable();
    turret.enable();
    let directions = [
        gpiob.pb8.into_push_pull_output().erase(),
        gpiob.pb9.into_push_pull_output().erase(),
    ];
    let beacon = gpioc.pc13.into_push_pull_output().erase();
    let mut board = board::Board::new(
        inputs,
        [left, right],
        directions,
        gripper,
        turret,
        beacon,
        0x5eed_0001,
    );

    // SysTick: one interrupt per millisecond of the core clock.
    let mut syst = cp.SYST;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(clocks.sysclk().raw() / 1_000 - 1);
    syst.clear_current();
    syst.enable_counter();
    syst.enable_interrupt();

    let mut program = Program::new(Params::default());
    let mut next = 0u32;
    loop {
        let now = MILLIS.load(Ordering::Relaxed);
        if now.wrapping_sub(next) < u32::MAX / 2 {
            // Due (or late: a tick that overran its period starts the next one at once).
            program.tick(&mut board, now);
            next = next.wrapping_add(TICK_MS);
        } else {
            cortex_m::asm::wfi();
        }
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // The firmware has no reachable panic (rule F-7); the board's drivers might.
    loop {
        cortex_m::asm::wfi();
    }
}
