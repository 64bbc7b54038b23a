//! `cloudpose_to_log PHONE.csv CAR.csv OUT.log [--car-gps-truth]`: the cloudpose smartphone
//! driving dataset merged into one log of the crate's format (what is taken from each file
//! and how: [`deadreckon_tools::cloudpose`]).

use deadreckon::log::own::write_record;
use deadreckon_tools::cloudpose::merge;
use std::io::{BufWriter, Write};

fn fail(msg: String) -> ! {
    eprintln!("cloudpose_to_log: {msg}");
    std::process::exit(2)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let truth = args.iter().any(|a| a == "--car-gps-truth");
    let files: Vec<&String> = args.iter().filter(|a| !a.starts_with("--")).collect();
    let [phone_path, car_path, out_path] = files.as_slice() else {
        fail("usage: cloudpose_to_log PHONE.csv CAR.csv OUT.log [--car-gps-truth]".into())
    };
    let (out, st) = merge(phone_path, car_path, truth).unwrap_or_else(|e| fail(e));
    let f = std::fs::File::create(out_path).unwrap_or_else(|e| fail(format!("{out_path}: {e}")));
    let mut w = BufWriter::new(f);
    let res = (|| -> std::io::Result<()> {
        writeln!(
            w,
            "# deadreckon log merged from {phone_path} (phone) and {car_path} (car CAN speed)"
        )?;
        for r in &out {
            write_record(&mut w, r)?;
        }
        w.flush()
    })();
    res.unwrap_or_else(|e| fail(format!("{out_path}: {e}")));
    let dists = &st.gps_dists_m;
    let med = dists.get(dists.len() / 2).copied().unwrap_or(f64::NAN);
    eprintln!(
        "{out_path}: {} records ({} phone fixes, {} SPD); UTC offset {:+.2} h; bad rows phone {}, car {}; phone vs car GPS at equal times (±50 ms): median {med:.1} m over {} pairs",
        out.len(),
        st.phone_fixes,
        st.spd,
        st.offset_s / 3600.0,
        st.bad_rows.0,
        st.bad_rows.1,
        dists.len()
    );
}
