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

/// Runs the fusion filter without std: a few fixes and speeds, then the 95 % radius.
#[unsafe(no_mangle)]
pub extern "C" fn deadreckon_nostd_fusion(lat_deg: f64, lon_deg: f64, speed_mps: f64) -> f64 {
    use deadreckon::filter::{Fusion, FusionSettings, Input, Navigator};
    use deadreckon::gnss::GnssFix;
    let Ok(mut f) = Fusion::new(FusionSettings::default()) else {
        return -1.0;
    };
    for i in 0..3 {
        let t = i as f64;
        f.push(&Input::Speed {
            t_s: t,
            mps: speed_mps,
        });
        f.push(&Input::YawRate { t_s: t, rad_s: 0.0 });
        f.push(&Input::Fix(GnssFix::new(t, lat_deg + 1e-5 * t, lon_deg)));
    }
    f.estimate(5.0).map_or(-1.0, |e| e.radius95_m)
}
