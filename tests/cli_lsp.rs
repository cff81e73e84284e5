//! `mindartc lsp` (rule CLI-7) over real stdin/stdout: the handshake, a published diagnostic,
//! shutdown and exit 0. The protocol itself is tested in `lsp/tests/session.rs`.

use std::io::Write;
use std::process::{Command, Stdio};

fn frame(v: serde_json::Value) -> String {
    let body = v.to_string();
    format!("Content-Length: {}\r\n\r\n{body}", body.len())
}

#[test]
fn lsp_over_stdio_answers_and_exits_cleanly() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mindartc"))
        .arg("lsp")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot run mindartc lsp: {e}"));
    let script = [
        frame(serde_json::json!({"jsonrpc": "2.0", "id": 1, "method": "initialize", "params": {"capabilities": {}}})),
        frame(serde_json::json!({"jsonrpc": "2.0", "method": "initialized", "params": {}})),
        frame(serde_json::json!({"jsonrpc": "2.0", "method": "textDocument/didOpen", "params": {"textDocument": {
            "uri": "untitled:a.mbl", "languageId": "mbl", "version": 1, "text": "program {"}}})),
    ]
    .concat();
    let mut stdin = child.stdin.take().unwrap_or_else(|| panic!("no stdin"));
    stdin
        .write_all(script.as_bytes())
        .unwrap_or_else(|e| panic!("write: {e}"));
    // Read until the diagnostics are published, then shut down.
    let mut stdout_pipe = child.stdout.take().unwrap_or_else(|| panic!("no stdout"));
    let (tx, rx) = std::sync::mpsc::channel::<Vec<u8>>();
    let reader = std::thread::spawn(move || {
        use std::io::Read;
        let mut buf = [0u8; 4096];
        while let Ok(n) = stdout_pipe.read(&mut buf) {
            if n == 0 || tx.send(buf[..n].to_vec()).is_err() {
                break;
            }
        }
    });
    let mut seen = Vec::new();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while !String::from_utf8_lossy(&seen).contains("publishDiagnostics") {
        let left = deadline.saturating_duration_since(std::time::Instant::now());
        match rx.recv_timeout(left) {
            Ok(chunk) => seen.extend(chunk),
            Err(e) => panic!(
                "no diagnostics published: {e}: {}",
                String::from_utf8_lossy(&seen)
            ),
        }
    }
    let tail = [
        frame(serde_json::json!({"jsonrpc": "2.0", "id": 2, "method": "shutdown"})),
        frame(serde_json::json!({"jsonrpc": "2.0", "method": "exit"})),
    ]
    .concat();
    stdin
        .write_all(tail.as_bytes())
        .unwrap_or_else(|e| panic!("write: {e}"));
    drop(stdin);
    let out = child
        .wait_with_output()
        .unwrap_or_else(|e| panic!("wait: {e}"));
    if reader.join().is_err() {
        panic!("reader thread panicked");
    }
    while let Ok(chunk) = rx.try_recv() {
        seen.extend(chunk);
    }
    let stdout = String::from_utf8_lossy(&seen);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("\"hoverProvider\":true"), "{stdout}");
    assert!(
        stdout.contains("textDocument/publishDiagnostics"),
        "{stdout}"
    );
    assert!(stdout.contains("E010"), "{stdout}");
    assert!(stdout.contains("\"id\":2"), "{stdout}");
}
