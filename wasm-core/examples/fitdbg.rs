use dlo_core::fitting::fit_cross_validated;
use dlo_core::geometry::Point;
fn main() {
    let lines: Vec<Vec<[f64; 2]>> =
        serde_json::from_str(&std::fs::read_to_string("/tmp/out/lines.json").unwrap()).unwrap();
    for l in lines.iter().take(2) {
        let pts: Vec<Point> = l.iter().map(|p| Point::new(p[0], p[1])).collect();
        let f = fit_cross_validated(&pts, 1).unwrap();
        println!(
            "order {} y(9)={} first {:?} xs {:?}",
            f.order,
            f.eval(9.0),
            l[0],
            l.iter().map(|p| p[0] as i64).collect::<Vec<_>>()
        );
    }
}
