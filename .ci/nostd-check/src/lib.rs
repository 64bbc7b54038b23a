//! Proves that the deadreckon core builds without std: this crate supplies its own panic
//! handler, so linking std anywhere in the graph fails with a duplicate `panic_impl`.
#![no_std]

use core::panic::PanicInfo;
use deadreckon::angle::wrap_deg_360;

#[panic_handler]
fn panic(_info: &PanicInfo) -> ! {
    loop {}
}

/// Entry point for a bare-metal target; on the host it only needs to link as a static object.
#[unsafe(no_mangle)]
pub extern "C" fn deadreckon_nostd_entry(x: f64) -> f64 {
    wrap_deg_360(x)
}
