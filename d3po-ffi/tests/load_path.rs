//! `d3po_policy_load_path` refuses a file larger than the model format allows
//! before reading it (issue 17: a 1 GiB file cost 1 GiB, `/dev/zero` ran out
//! of memory). A sparse file one byte over the limit (its size says so) and
//! `/dev/zero` (no size; the read stops one byte past the limit) both come
//! back with `D3PO_MODEL_TOO_LARGE`, and a file of exactly the limit is read
//! and judged by its contents instead.

use std::ffi::CString;

use d3po::{d3po_policy, d3po_policy_load_path, d3po_result};
use d3po_infer::limits::MAX_FILE_LEN;

fn load(path: &str) -> d3po_result {
    let c_path = CString::new(path).unwrap();
    let mut out: *mut d3po_policy = std::ptr::null_mut();
    // SAFETY: a NUL-terminated string and a valid out-pointer.
    let rc = unsafe { d3po_policy_load_path(c_path.as_ptr(), &mut out) };
    assert!(out.is_null(), "{path}: a handle was written on {rc:?}");
    rc
}

fn sparse_file(name: &str, len: usize) -> String {
    let dir = std::env::temp_dir().join(format!("d3po-ffi-load-path-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::File::create(&path)
        .unwrap()
        .set_len(len as u64)
        .unwrap();
    path.to_str().unwrap().to_owned()
}

#[test]
fn files_over_the_format_limit_are_refused_unread() {
    let over = sparse_file("over.d3po", MAX_FILE_LEN + 1);
    assert_eq!(load(&over), d3po_result::D3PO_MODEL_TOO_LARGE);
    // At the limit the file is read; zeros are no model.
    let at = sparse_file("at.d3po", MAX_FILE_LEN);
    assert_eq!(load(&at), d3po_result::D3PO_MODEL_INVALID);
    assert_eq!(load("/dev/zero"), d3po_result::D3PO_MODEL_TOO_LARGE);
    assert_eq!(load("/nonexistent/model.d3po"), d3po_result::D3PO_IO);
    let _ = std::fs::remove_file(over);
    let _ = std::fs::remove_file(at);
}
