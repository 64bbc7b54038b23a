//! The whole pipeline, log bytes to estimates: reader (any format), record → input
//! conversion, fusion. Never a panic; accounting holds; state finite and SPD.
#![no_main]

use deadreckon::filter::state::is_spd;
use deadreckon::filter::{Fusion, FusionSettings, Navigator};
use deadreckon::log::{ReadOptions, Reader};
use deadreckon::pipeline::{Item, Pipeline, PipelineConfig};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut reader = Reader::new(data, &ReadOptions::default());
    let Ok(mut pipeline) = Pipeline::new(PipelineConfig::default()) else {
        return;
    };
    let Ok(mut fusion) = Fusion::new(FusionSettings::default()) else {
        return;
    };
    while let Ok(Some(r)) = reader.next_record() {
        if let Some(Item::Input(i)) = pipeline.push(&r) {
            fusion.push(&i);
            if let Some(st) = fusion.state() {
                assert!(st.x.iter().all(|v| v.is_finite()));
                assert!(is_spd(&st.p));
            }
            if let Some(e) = fusion.estimate(i.t_s()) {
                assert!(e.lat_deg.is_finite() && e.lon_deg.is_finite() && e.radius95_m.is_finite());
            }
        }
    }
    let s = reader.stats();
    assert_eq!(s.lines, s.accepted + s.rejected_total());
});
