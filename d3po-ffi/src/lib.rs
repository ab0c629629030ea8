//! C ABI over d3po-infer (filled in by the FFI issue).
