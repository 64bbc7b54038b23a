//! A realistic NMEA stream: a car driving a loop, RMC, GGA, VTG, GSA and three GSV per
//! epoch (7 lines), alternating 1 Hz and 10 Hz stretches, across a midnight.

fn cs(body: &str) -> String {
    let x = deadreckon::log::checksum(body);
    format!("${body}*{x:02X}\r\n")
}

fn dm(v: f64, deg_digits: usize) -> String {
    let d = v.abs().floor();
    let m = (v.abs() - d) * 60.0;
    format!("{:0w$}{:07.4}", d as u32, m, w = deg_digits)
}

/// About `lines` lines of NMEA (rounded up to whole epochs).
pub fn generate(lines: usize) -> Vec<u8> {
    let mut out = String::with_capacity(lines * 72);
    out.push_str("# Date: 2024-06-30\n");
    let base = chrono::NaiveDate::from_ymd_opt(2024, 6, 30).unwrap_or_default();
    let mut t: f64 = 86_400.0 - 3_600.0; // 23:00:00 on the base day
    let (mut lat, mut lon) = (48.117_3f64, 11.516_7f64);
    let mut n = 0;
    let mut epoch = 0u64;
    while n < lines {
        let hz10 = (epoch / 600) % 2 == 1;
        let dt = if hz10 { 0.1 } else { 1.0 };
        let course = (epoch as f64 * 0.05) % 360.0;
        let speed_mps = 13.9 + (epoch % 100) as f64 * 0.01;
        lat += speed_mps * dt * course.to_radians().cos() / 111_320.0;
        lon += speed_mps * dt * course.to_radians().sin() / (111_320.0 * lat.to_radians().cos());
        // Whole centiseconds, so 10 Hz times print exactly.
        let cs_total = (t * 100.0).round() as u64;
        let days = cs_total / 8_640_000;
        let c = cs_total % 8_640_000;
        let hms = format!(
            "{:02}{:02}{:02}.{:02}",
            c / 360_000,
            (c / 6_000) % 60,
            (c / 100) % 60,
            c % 100
        );
        let d = base + chrono::Days::new(days);
        let date = d.format("%d%m%y").to_string();
        let pos = format!("{},N,{},E", dm(lat, 2), dm(lon, 3));
        let kn = speed_mps * 3600.0 / 1852.0;
        out += &cs(&format!(
            "GPRMC,{hms},A,{pos},{kn:.2},{course:.2},{date},3.1,E,A"
        ));
        out += &cs(&format!("GPGGA,{hms},{pos},1,09,0.9,545.4,M,46.9,M,,"));
        out += &cs(&format!(
            "GPVTG,{course:.2},T,{:.2},M,{kn:.2},N,{:.2},K,A",
            (course + 356.9) % 360.0,
            speed_mps * 3.6
        ));
        out += &cs("GPGSA,A,3,04,05,09,12,17,20,24,28,29,,,,1.8,0.9,1.5");
        out += &cs("GPGSV,3,1,11,04,40,083,46,05,17,308,41,09,07,344,39,12,22,228,45");
        out += &cs("GPGSV,3,2,11,17,62,120,48,20,33,044,43,24,12,270,37,28,55,190,47");
        out += &cs("GPGSV,3,3,11,29,20,010,40,30,05,150,,31,01,330,");
        n += 7;
        epoch += 1;
        t += dt;
    }
    out.into_bytes()
}
