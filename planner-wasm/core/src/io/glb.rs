//! The glTF 2.0 binary container (`.glb`), shared by the scene and motion exporters.
//!
//! [`BinBuffer`] collects the one binary buffer and its buffer views (each view 4-byte aligned,
//! as accessors of 4-byte components require); [`glb_bytes`] wraps a finished JSON document and
//! that buffer into the GLB layout: 12-byte header, JSON chunk padded with spaces, BIN chunk
//! padded with zeros (left out when the buffer is empty).

use serde_json::{json, Value};

/// `bufferView.target` for vertex attributes.
pub(crate) const ARRAY_BUFFER: u32 = 34962;
/// `bufferView.target` for indices.
pub(crate) const ELEMENT_ARRAY_BUFFER: u32 = 34963;

/// The binary buffer of a GLB and the JSON of its buffer views.
#[derive(Default)]
pub(crate) struct BinBuffer {
    /// Buffer bytes so far.
    pub bin: Vec<u8>,
    /// `bufferViews` entries, in order.
    pub views: Vec<Value>,
}

impl BinBuffer {
    /// Appends `data` as a new buffer view (4-byte aligned) and returns its index. `target` is
    /// [`ARRAY_BUFFER`] / [`ELEMENT_ARRAY_BUFFER`] for mesh data, `None` for animation data
    /// (glTF forbids a target there).
    pub fn push_view(&mut self, data: &[u8], target: Option<u32>) -> usize {
        while self.bin.len() & 3 != 0 {
            self.bin.push(0);
        }
        let mut view = json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": data.len()});
        if let Some(t) = target {
            view["target"] = json!(t);
        }
        self.views.push(view);
        self.bin.extend_from_slice(data);
        self.views.len() - 1
    }

    /// Sets `bufferViews` and (when there is data) `buffers` on `doc` and returns the GLB bytes.
    pub fn finish(mut self, mut doc: Value) -> Vec<u8> {
        while self.bin.len() & 3 != 0 {
            self.bin.push(0);
        }
        doc["bufferViews"] = Value::Array(self.views);
        if !self.bin.is_empty() {
            doc["buffers"] = Value::Array(vec![json!({"byteLength": self.bin.len()})]);
        }
        glb_bytes(&doc, &self.bin)
    }
}

/// Little-endian bytes of `f32` values.
pub(crate) fn f32_bytes(values: impl IntoIterator<Item = f32>) -> Vec<u8> {
    values.into_iter().flat_map(f32::to_le_bytes).collect()
}

/// Little-endian bytes of `u32` values.
pub(crate) fn u32_bytes(values: impl IntoIterator<Item = u32>) -> Vec<u8> {
    values.into_iter().flat_map(u32::to_le_bytes).collect()
}

/// The GLB file of a JSON document and its binary buffer (`bin` must already be 4-byte padded
/// or is padded here; an empty `bin` gives a file without BIN chunk).
pub(crate) fn glb_bytes(doc: &Value, bin: &[u8]) -> Vec<u8> {
    let mut js = serde_json::to_vec(doc).unwrap_or_default();
    while js.len() & 3 != 0 {
        js.push(b' ');
    }
    let pad = (4 - bin.len() % 4) % 4;
    let bin_len = bin.len() + pad;
    let total = 12 + 8 + js.len() + if bin.is_empty() { 0 } else { 8 + bin_len };
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(js.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&js);
    if !bin.is_empty() {
        out.extend_from_slice(&(bin_len as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(bin);
        out.extend(std::iter::repeat_n(0u8, pad));
    }
    out
}
