#!/usr/bin/env bash
# Tests the editor grammars against one corpus of .mbl files, the one the pest grammar's own
# tests parse (examples, test programs, the stdlib, the parser's fuzz seeds):
#   0. every keyword of lang/src/syntax/mbl.pest is in the TextMate grammar and grammar.js;
#   1. TextMate (editors/vscode): the assertion file passes `vscode-tmgrammar-test`, and no
#      corpus file has a character the grammar scopes `invalid.illegal`;
#   2. tree-sitter (editors/tree-sitter-mbl): every corpus file parses without an ERROR or
#      MISSING node — with `tree-sitter parse` when the CLI is installed (and then the
#      committed src/parser.c must equal a fresh `tree-sitter generate`), else through the
#      `tree-sitter` Python binding (PyPI) over the committed src/parser.c.
# A tool that cannot be installed is reported loudly and its checks are skipped, not failed.
# Tools are installed once under $MBL_EDITOR_TOOLS (default ~/.cache/mindartc-editor-tools).
# Ends with `editors: N passed, N failed, N skipped`; exits 1 when anything failed.
set -u
cd "$(dirname "$0")/.." || exit 2
TOOLS=${MBL_EDITOR_TOOLS:-$HOME/.cache/mindartc-editor-tools}
mkdir -p "$TOOLS"
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

passed=0
failed=0
skipped=0
ok() { passed=$((passed + 1)); echo "ok   $*"; }
bad() { failed=$((failed + 1)); echo "FAIL $*"; }
skip() {
    skipped=$((skipped + 1))
    echo "!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!"
    echo "!!! SKIPPED: $*"
    echo "!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!"
}

mapfile -t CORPUS < <(find examples lang/tests/programs stdlib fuzz/seeds/parse -name '*.mbl' | sort)
echo "corpus: ${#CORPUS[@]} files"
[ "${#CORPUS[@]}" -ge 10 ] || bad "corpus: only ${#CORPUS[@]} files found"

# ---- 0. keywords ----
if ! command -v python3 >/dev/null; then
    skip "keyword check: python3 is not installed"
elif python3 - <<'EOF'; then ok "keywords of mbl.pest are in both grammars"; else bad "keywords"; fi
import json, re, sys
pest = open("lang/src/syntax/mbl.pest").read()
kws = sorted(set(re.findall(r'^kw_\w+\s*=\s*@\{\s*"(\w+)"', pest, re.M)))
tm = json.dumps(json.load(open("editors/vscode/syntaxes/mbl.tmLanguage.json")))
ts = open("editors/tree-sitter-mbl/grammar.js").read()
# `option` and `stack` are not reserved (types before `<`); the TextMate grammar scopes them as types.
missing_tm = [k for k in kws if not re.search(r'[(|\\b]' + k + r'[|)\\]', tm)]
missing_ts = [k for k in kws if "'" + k + "'" not in ts]
if missing_tm or missing_ts or len(kws) < 40:
    print("missing in TextMate:", missing_tm, "missing in tree-sitter:", missing_ts, len(kws))
    sys.exit(1)
EOF

# ---- 1. TextMate ----
NPM_DIR="$TOOLS/npm"
TMTEST="$NPM_DIR/node_modules/.bin/vscode-tmgrammar-test"
TMSNAP="$NPM_DIR/node_modules/.bin/vscode-tmgrammar-snap"
if [ ! -x "$TMTEST" ] && command -v npm >/dev/null; then
    mkdir -p "$NPM_DIR"
    (cd "$NPM_DIR" && timeout 300 npm install --no-audit --no-fund --silent vscode-tmgrammar-test@0.1.3 >"$WORK/npm.log" 2>&1) ||
        tail -5 "$WORK/npm.log"
fi
if [ -x "$TMTEST" ] && [ -x "$TMSNAP" ]; then
    G=editors/vscode/syntaxes/mbl.tmLanguage.json
    if "$TMTEST" -g "$G" editors/vscode/tests/syntax.test.mbl >"$WORK/tm.log" 2>&1; then
        ok "TextMate: editors/vscode/tests/syntax.test.mbl"
    else
        cat "$WORK/tm.log"
        bad "TextMate: editors/vscode/tests/syntax.test.mbl"
    fi
    mkdir -p "$WORK/tm"
    for f in "${CORPUS[@]}"; do cp "$f" "$WORK/tm/$(echo "$f" | tr / _)"; done
    if "$TMSNAP" --config editors/vscode/package.json --updateSnapshot "$WORK/tm/*.mbl" >"$WORK/snap.log" 2>&1; then
        illegal=$(grep -l "invalid.illegal" "$WORK"/tm/*.snap 2>/dev/null)
        if [ -z "$illegal" ]; then
            ok "TextMate: ${#CORPUS[@]} corpus files tokenize with no illegal character"
        else
            grep -B3 "invalid.illegal" $illegal | head -40
            bad "TextMate: illegal characters in $(echo "$illegal" | wc -l) corpus files"
        fi
    else
        cat "$WORK/snap.log"
        bad "TextMate: vscode-tmgrammar-snap failed"
    fi
else
    skip "TextMate tests: vscode-tmgrammar-test could not be installed from npm (is npm reachable?)"
fi

# ---- 2. tree-sitter ----
TSDIR=editors/tree-sitter-mbl
TS=$(command -v tree-sitter || true)
[ -z "$TS" ] && [ -x "$TOOLS/cargo/bin/tree-sitter" ] && TS="$TOOLS/cargo/bin/tree-sitter"
if [ -n "$TS" ]; then
    cp -r "$TSDIR" "$WORK/ts"
    if (cd "$WORK/ts" && "$TS" generate >"$WORK/gen.log" 2>&1); then
        if cmp -s "$WORK/ts/src/parser.c" "$TSDIR/src/parser.c"; then
            ok "tree-sitter: committed src/parser.c is what grammar.js generates"
        else
            bad "tree-sitter: src/parser.c is stale: run \`tree-sitter generate\` in $TSDIR and commit it"
        fi
        abs=()
        for f in "${CORPUS[@]}"; do abs+=("$PWD/$f"); done
        if (cd "$WORK/ts" && "$TS" parse --quiet "${abs[@]}" >"$WORK/parse.log" 2>&1) &&
            ! grep -q -E "ERROR|MISSING" "$WORK/parse.log"; then
            ok "tree-sitter: ${#CORPUS[@]} corpus files parse without error (tree-sitter parse)"
        else
            head -40 "$WORK/parse.log"
            bad "tree-sitter parse: error nodes in the corpus"
        fi
    else
        cat "$WORK/gen.log"
        bad "tree-sitter generate"
    fi
else
    VENV="$TOOLS/venv"
    if [ ! -x "$VENV/bin/python" ]; then
        python3 -m venv "$VENV" >/dev/null 2>&1 &&
            timeout 300 "$VENV/bin/pip" install --quiet tree-sitter >"$WORK/pip.log" 2>&1 ||
            { tail -5 "$WORK/pip.log" 2>/dev/null; rm -rf "$VENV"; }
    fi
    if [ -x "$VENV/bin/python" ] && command -v cc >/dev/null; then
        echo "tree-sitter CLI not installed: parsing through the Python binding over the committed parser"
        if cc -O1 -shared -fPIC -I "$TSDIR/src" "$TSDIR/src/parser.c" -o "$WORK/mbl.so" 2>"$WORK/cc.log"; then
            if "$VENV/bin/python" - "$WORK/mbl.so" "${CORPUS[@]}" <<'EOF'; then
import ctypes, sys, warnings
from tree_sitter import Language, Parser
warnings.simplefilter("ignore")
lib = ctypes.CDLL(sys.argv[1])
lib.tree_sitter_mbl.restype = ctypes.c_void_p
parser = Parser(Language(lib.tree_sitter_mbl()))
bad = 0
for path in sys.argv[2:]:
    tree = parser.parse(open(path, "rb").read())
    stack = [tree.root_node]
    while stack:
        n = stack.pop()
        if n.is_error or n.is_missing:
            print(f"{path}:{n.start_point[0] + 1}:{n.start_point[1] + 1}: {'ERROR' if n.is_error else 'MISSING'} {n.type}")
            bad += 1
            break
        stack.extend(n.children)
sys.exit(1 if bad else 0)
EOF
                ok "tree-sitter: ${#CORPUS[@]} corpus files parse without error (Python binding)"
            else
                bad "tree-sitter: error nodes in the corpus"
            fi
        else
            cat "$WORK/cc.log"
            bad "tree-sitter: src/parser.c does not compile"
        fi
    else
        skip "tree-sitter tests: neither the tree-sitter CLI nor the Python binding (PyPI tree-sitter) and a C compiler are available"
    fi
fi

echo "editors: $passed passed, $failed failed, $skipped skipped"
[ "$failed" -eq 0 ]
