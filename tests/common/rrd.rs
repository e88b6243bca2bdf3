//! A `.rrd` file decoded with the rerun crate's own reader.

use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};
use rerun::StoreKind;
use std::collections::BTreeMap;
use std::path::Path;

/// The recording's scalar series: entity path -> (sim_time or other time, value), sorted;
/// and every entity path with any data; and whether a blueprint came with it.
pub struct Decoded {
    pub scalars: BTreeMap<String, Vec<(i64, f64)>>,
    pub entities: Vec<String>,
    pub blueprint: bool,
    /// Every data chunk: its entity and when its first and last rows were logged (ns since
    /// the epoch, from the row ids), in the order the chunks were written.
    pub chunks: Vec<(String, u64, u64)>,
    /// The components logged to each entity (`Mesh3D:vertex_positions`, ...).
    pub components: BTreeMap<String, Vec<String>>,
    /// The entities of the blueprint that came with it.
    pub blueprint_entities: Vec<String>,
    /// The rows on the `sim_time` timeline of every entity.
    pub sim_rows: BTreeMap<String, usize>,
}

pub fn decode(path: &Path) -> Decoded {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let scalar = rerun::Scalars::descriptor_scalars().component;
    let mut out = Decoded {
        scalars: BTreeMap::new(),
        entities: Vec::new(),
        blueprint: false,
        chunks: Vec::new(),
        sim_rows: BTreeMap::new(),
        blueprint_entities: Vec::new(),
        components: BTreeMap::new(),
    };
    for msg in DecoderApp::decode_eager(file).unwrap() {
        let LogMsg::ArrowMsg(store, arrow) = msg.unwrap() else {
            continue;
        };
        let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
        if store.kind() == StoreKind::Blueprint {
            out.blueprint = true;
            out.blueprint_entities.push(chunk.entity_path().to_string());
            continue;
        }
        let entity = chunk.entity_path().to_string();
        let logged: Vec<u64> = chunk
            .row_ids()
            .map(|r| r.as_tuid().nanos_since_epoch())
            .collect();
        let (first, last) = (logged.iter().min(), logged.iter().max());
        if let (Some(&first), Some(&last)) = (first, last) {
            out.chunks.push((entity.clone(), first, last));
        }
        if !out.entities.contains(&entity) {
            out.entities.push(entity.clone());
        }
        let logged = out.components.entry(entity.clone()).or_default();
        logged.extend(chunk.components().keys().map(|c| c.to_string()));
        if let Some(t) = chunk.timelines().get(&"sim_time".into()) {
            *out.sim_rows.entry(entity.clone()).or_default() += t.times_raw().len();
        }
        let Some(time) = chunk
            .timelines()
            .get(&"sim_time".into())
            .or_else(|| chunk.timelines().values().next())
        else {
            continue;
        };
        let times: Vec<i64> = time.times_raw().to_vec();
        let values: Vec<&[f64]> = chunk.iter_slices::<f64>(scalar).collect();
        if values.is_empty() {
            continue;
        }
        let series = out.scalars.entry(entity).or_default();
        for (t, v) in times.iter().zip(values) {
            assert_eq!(v.len(), 1, "one scalar per row");
            series.push((*t, v[0]));
        }
    }
    for s in out.scalars.values_mut() {
        s.sort_by_key(|p| p.0);
    }
    out
}
