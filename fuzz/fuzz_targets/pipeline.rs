//! The whole path, log bytes to estimates: reader (any format), then `DeadReckoner` (reorder
//! window, record → input conversion, fusion). Never a panic; accounting holds; state finite
//! and SPD; estimates finite.
#![no_main]

use deadreckon::DeadReckoner;
use deadreckon::filter::{Fusion, FusionSettings};
use deadreckon::log::{ReadOptions, Reader};
use deadreckon::pipeline::{Grid, PipelineConfig};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut reader = Reader::new(data, &ReadOptions::default());
    let Ok(fusion) = Fusion::new(FusionSettings::default()) else {
        return;
    };
    let Ok(grid) = Grid::new(1.0) else {
        return;
    };
    let Ok(mut dr) = DeadReckoner::with_schedule(PipelineConfig::default(), fusion, grid) else {
        return;
    };
    let mut check = |s: &deadreckon::pipeline::Sample| {
        let e = &s.estimate;
        assert!(e.lat_deg.is_finite() && e.lon_deg.is_finite() && e.radius95_m.is_finite());
    };
    let mut pushed = 0u64;
    while let Ok(Some(r)) = reader.next_record() {
        dr.push_sampled(&r, &mut check);
        pushed += 1;
        if let Some(st) = dr.navigator().state() {
            assert!(st.x.iter().all(|v| v.is_finite()));
            assert!(st.is_healthy());
        }
    }
    dr.finish(&mut check);
    let s = reader.stats();
    assert_eq!(s.lines, s.accepted + s.rejected_total());
    assert_eq!(dr.stats().order.records, pushed);
});
