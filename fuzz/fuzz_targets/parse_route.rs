//! The track.route parser (src/model/track/route.rs) on arbitrary bytes, for each support: no
//! crash, no panic, and an accepted table's every value at any place is finite and the gap within
//! [0, 0.1] m.
#![no_main]

use libfuzzer_sys::fuzz_target;
use traintrack::model::track::route::{Route, RouteTable, MAX_GAP};
use traintrack::model::{Support, TrackConfig};

fuzz_target!(|data: &[u8]| {
    for support in Support::ALL {
        let Ok(table) = RouteTable::parse(data, support) else {
            continue;
        };
        let route = Route::from_parsed(table);
        let cfg = TrackConfig::default();
        for x in [-1e9, -1.0, 0.0, 0.3125, 1.0, 1e3, 1e9] {
            let local = route.local(&cfg, x);
            assert!(local.iter().all(|v| v.is_finite()), "{local:?}");
            assert!((0.0..=MAX_GAP).contains(&route.gap(x)));
        }
    }
});
