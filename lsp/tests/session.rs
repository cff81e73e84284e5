//! Scripted editor sessions against the server through `Connection::memory()`: open, edit
//! into an error, hover, go to definition (into the stdlib's virtual document), references,
//! code actions, formatting, symbols and semantic tokens. Responses are insta snapshots with
//! the checkout's path replaced by `$ROOT`.

use lsp_server::{Connection, Message, Notification, Request, RequestId};
use serde_json::{json, Value};
use std::time::Duration;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

fn root() -> String {
    std::fs::canonicalize(ROOT)
        .map(|p| p.display().to_string())
        .unwrap_or_else(|_| ROOT.to_string())
}

fn uri_of(rel: &str) -> String {
    format!("file://{}/{rel}", root())
}

struct Client {
    conn: Connection,
    next: i32,
    server: Option<std::thread::JoinHandle<()>>,
    /// Notifications seen while waiting for something else.
    seen: Vec<Notification>,
}

impl Client {
    fn start() -> Client {
        let (server, conn) = Connection::memory();
        let handle = std::thread::spawn(move || {
            if let Err(e) = mindart_lsp::run(&server) {
                panic!("server failed: {e}");
            }
        });
        let mut c = Client {
            conn,
            next: 0,
            server: Some(handle),
            seen: Vec::new(),
        };
        let caps = c.request("initialize", json!({ "capabilities": {} }));
        assert!(
            caps["capabilities"]["hoverProvider"] == json!(true),
            "{caps}"
        );
        c.notify("initialized", json!({}));
        c
    }

    fn recv(&self) -> Message {
        match self.conn.receiver.recv_timeout(Duration::from_secs(60)) {
            Ok(m) => m,
            Err(e) => panic!("no message from the server: {e}"),
        }
    }

    fn request(&mut self, method: &str, params: Value) -> Value {
        self.next += 1;
        let id = RequestId::from(self.next);
        let req = Request::new(id.clone(), method.to_string(), params);
        if let Err(e) = self.conn.sender.send(Message::Request(req)) {
            panic!("send: {e}");
        }
        loop {
            match self.recv() {
                Message::Response(r) if r.id == id => {
                    return match r.response_result {
                        Ok(v) => v,
                        Err(e) => json!({ "error": e.message }),
                    }
                }
                Message::Notification(n) => self.seen.push(n),
                _ => {}
            }
        }
    }

    fn notify(&self, method: &str, params: Value) {
        let n = Notification::new(method.to_string(), params);
        if let Err(e) = self.conn.sender.send(Message::Notification(n)) {
            panic!("send: {e}");
        }
    }

    /// The diagnostics published for `uri` at `version` (older publications skipped).
    fn diagnostics(&mut self, uri: &str, version: i32) -> Value {
        let matches = |n: &Notification| {
            n.method == "textDocument/publishDiagnostics"
                && n.params["uri"] == json!(uri)
                && n.params["version"] == json!(version)
        };
        if let Some(i) = self.seen.iter().position(matches) {
            return self.seen.remove(i).params["diagnostics"].clone();
        }
        loop {
            if let Message::Notification(n) = self.recv() {
                if matches(&n) {
                    return n.params["diagnostics"].clone();
                }
            }
        }
    }

    fn open(&mut self, uri: &str, text: &str) -> Value {
        self.notify(
            "textDocument/didOpen",
            json!({ "textDocument": { "uri": uri, "languageId": "mbl", "version": 1, "text": text } }),
        );
        self.diagnostics(uri, 1)
    }

    fn at(&mut self, method: &str, uri: &str, line: u32, character: u32) -> Value {
        self.request(
            method,
            json!({
                "textDocument": { "uri": uri },
                "position": { "line": line, "character": character },
                "context": { "includeDeclaration": true },
            }),
        )
    }

    fn stop(mut self) {
        let r = self.request("shutdown", Value::Null);
        assert_eq!(r, Value::Null);
        self.notify("exit", Value::Null);
        if let Some(h) = self.server.take() {
            if h.join().is_err() {
                panic!("server thread panicked");
            }
        }
    }
}

/// Pretty JSON with the checkout's path as `$ROOT`.
fn show(v: &Value) -> String {
    let s = serde_json::to_string_pretty(v).unwrap_or_default();
    s.replace(&root(), "$ROOT")
}

/// Line and column (0-based, ASCII text) of the first `needle` after `after`.
fn find(text: &str, after: &str, needle: &str) -> (u32, u32) {
    let from = text.find(after).unwrap_or(0);
    let at = from + text[from..].find(needle).unwrap_or(0);
    let line = text[..at].matches('\n').count();
    let col = at - text[..at].rfind('\n').map_or(0, |i| i + 1);
    (line as u32, col as u32)
}

const DEMO: &str = "import \"mindart\"

program Demo on MinDART {
    param speed: real = 0.5
    var turns: int = 0

    initial state Roam {
        behavior Avoid priority 2 when bump_front {
            turns = turns + 1
            drive(-speed, -speed) for 1s
        }
        behavior Wander priority 1 always {
            if turns == 3 {
                goto Roam
            }
            drive(speed, speed) for 500ms
        }
    }
}
";

#[test]
fn scripted_session() {
    let mut c = Client::start();
    let uri = uri_of("lsp/tests/demo.mbl");
    let opened = c.open(&uri, DEMO);
    assert_eq!(opened, json!([]), "{opened}");

    let mut out = String::new();
    let mut step = |name: &str, v: &Value| {
        out.push_str(&format!("== {name}\n{}\n", show(v)));
    };
    let (l, ch) = find(DEMO, "turns = turns", "turns + 1");
    step(
        "hover var use",
        &c.at("textDocument/hover", &uri, l, ch + 1),
    );
    let (l, ch) = find(DEMO, "drive(-speed", "speed");
    step("hover param use", &c.at("textDocument/hover", &uri, l, ch));
    let (l, ch) = find(DEMO, "when bump_front", "bump_front");
    step("hover sensor", &c.at("textDocument/hover", &uri, l, ch));
    step(
        "definition of sensor (stdlib)",
        &c.at("textDocument/definition", &uri, l, ch),
    );
    let (l, ch) = find(DEMO, "goto Roam", "Roam");
    step(
        "definition of state",
        &c.at("textDocument/definition", &uri, l, ch),
    );
    let (l, ch) = find(DEMO, "var turns", "turns");
    step(
        "references of var",
        &c.at("textDocument/references", &uri, l, ch),
    );
    let (l, ch) = find(DEMO, "drive(-speed", "drive");
    step("hover actuator", &c.at("textDocument/hover", &uri, l, ch));
    let virt = c.request(
        "mindart/stdlibDocument",
        json!({ "uri": "mindart-stdlib:///mindart.mbl" }),
    );
    let virt_text = virt.as_str().unwrap_or("");
    assert!(virt_text.contains("platform MinDART"), "{virt}");

    // Edit into an error: `turns == 3` becomes `turns = 3` (incremental change).
    let (l, ch) = find(DEMO, "if turns", "==");
    c.notify(
        "textDocument/didChange",
        json!({
            "textDocument": { "uri": uri, "version": 2 },
            "contentChanges": [{
                "range": { "start": { "line": l, "character": ch }, "end": { "line": l, "character": ch + 2 } },
                "text": "="
            }]
        }),
    );
    let diags = c.diagnostics(&uri, 2);
    step("diagnostics after the edit", &diags);
    let range = diags[0]["range"].clone();
    let actions = c.request(
        "textDocument/codeAction",
        json!({ "textDocument": { "uri": uri }, "range": range, "context": { "diagnostics": [] } }),
    );
    step("code actions", &actions);

    // Apply the action's edit as the editor would, then format a messy line.
    let edit = &actions[0]["edit"]["changes"][&uri][0];
    c.notify(
        "textDocument/didChange",
        json!({
            "textDocument": { "uri": uri, "version": 3 },
            "contentChanges": [ { "range": edit["range"], "text": edit["newText"] },
                { "range": { "start": { "line": 4, "character": 0 }, "end": { "line": 4, "character": 4 } }, "text": "  " } ]
        }),
    );
    step("diagnostics after the fix", &c.diagnostics(&uri, 3));
    step(
        "formatting",
        &c.request(
            "textDocument/formatting",
            json!({ "textDocument": { "uri": uri }, "options": { "tabSize": 4, "insertSpaces": true } }),
        ),
    );
    step(
        "document symbols",
        &c.request(
            "textDocument/documentSymbol",
            json!({ "textDocument": { "uri": uri } }),
        ),
    );
    let toks = c.request(
        "textDocument/semanticTokens/full",
        json!({ "textDocument": { "uri": uri } }),
    );
    let data: Vec<u64> = toks["data"]
        .as_array()
        .map(|a| a.iter().filter_map(Value::as_u64).collect())
        .unwrap_or_default();
    assert_eq!(data.len() % 5, 0);
    step(
        "semantic tokens of line 8 (delta line, delta start, length, type, modifiers)",
        &json!(data
            .chunks(5)
            .skip(22)
            .take(8)
            .map(<[u64]>::to_vec)
            .collect::<Vec<_>>()),
    );
    c.stop();
    insta::assert_snapshot!("scripted_session", out);
}

#[test]
fn hover_of_the_foragers_behaviors() {
    let mut c = Client::start();
    let uri = uri_of("examples/forager.mbl");
    let text = std::fs::read_to_string(format!("{ROOT}/examples/forager.mbl"))
        .unwrap_or_else(|e| panic!("read forager: {e}"));
    let diags = c.open(&uri, &text);
    assert_eq!(diags, json!([]), "{diags}");
    let mut out = String::new();
    let mut from = 0;
    while let Some(i) = text[from..].find("behavior ") {
        let at = from + i + "behavior ".len();
        let line = text[..at].matches('\n').count() as u32;
        let col = (at - text[..at].rfind('\n').map_or(0, |i| i + 1)) as u32;
        from = at;
        let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
        if !text[line_start..at].trim_start().starts_with("behavior") {
            continue; // a comment that mentions behaviors
        }
        let h = c.at("textDocument/hover", &uri, line, col);
        out.push_str(&format!(
            "== line {}\n{}\n\n",
            line + 1,
            h["contents"]["value"].as_str().unwrap_or("(no hover)")
        ));
    }
    assert!(out.matches("== line").count() >= 5, "{out}");
    c.stop();
    insta::assert_snapshot!("forager_behavior_hovers", out);
}

#[test]
fn code_actions_of_every_hazard_example() {
    let mut c = Client::start();
    let mut out = String::new();
    let mut names: Vec<String> = std::fs::read_dir(format!("{ROOT}/examples/hazards"))
        .unwrap_or_else(|e| panic!("read_dir: {e}"))
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .filter(|n| n.ends_with(".mbl"))
        .collect();
    names.sort();
    assert!(names.len() >= 13, "{names:?}");
    for n in names {
        let rel = format!("examples/hazards/{n}");
        let uri = uri_of(&rel);
        let text = std::fs::read_to_string(format!("{ROOT}/{rel}"))
            .unwrap_or_else(|e| panic!("read {rel}: {e}"));
        let diags = c.open(&uri, &text);
        let codes: Vec<&str> = diags
            .as_array()
            .map(|a| a.iter().filter_map(|d| d["code"].as_str()).collect())
            .unwrap_or_default();
        let actions = c.request(
            "textDocument/codeAction",
            json!({
                "textDocument": { "uri": uri },
                "range": { "start": { "line": 0, "character": 0 }, "end": { "line": 9999, "character": 0 } },
                "context": { "diagnostics": [] }
            }),
        );
        let brief: Vec<Value> = actions
            .as_array()
            .map(|a| {
                a.iter()
                    .map(|x| {
                        json!({
                            "title": x["title"],
                            "preferred": x["isPreferred"],
                            "edits": x["edit"]["changes"][&uri],
                        })
                    })
                    .collect()
            })
            .unwrap_or_default();
        out.push_str(&format!("== {n}: {codes:?}\n{}\n", show(&json!(brief))));
    }
    c.stop();
    insta::assert_snapshot!("hazard_code_actions", out);
}
