use jeffcott::map::{map_base, MapCell, MapKind, MapRequest};
use jeffcott::options::SteadyOptions;
use jeffcott::{Params, SignModel};
fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let mut params = Params::default();
    params.friction.sign = SignModel::Exact;
    let base = map_base(params, None);
    let mut req = MapRequest::new(
        MapKind::BackwardWhirl,
        base,
        vec![a[0], a[0] + 1.0],
        vec![a[1], a[1] + 1.0],
    )
    .unwrap();
    req.backward = SteadyOptions::default().backward(None, None, true).unwrap();
    if let MapCell::Backward(r) = req.cell(0) {
        println!("{:?}", r);
    }
}
