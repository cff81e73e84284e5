#!/usr/bin/env bash
# The replay page in a real browser (docs/replay.md, rules REPLAY-1..4 of docs/spec.md):
# Debian's Chromium at /usr/bin/chromium driven by playwright-core (npm; it never downloads a
# browser), headless, with a fresh profile. Checks a seeded forager run (robot count; drawn
# pose, heading and lane label at three times equal to the trace's; scrub and step move the
# clock exactly; no network request), a `verify` counterexample replayed with `run --script`,
# and a 100-robot one-hour run (load time, frame rate, file size). With `--screenshot` it
# also rewrites docs/replay-forager.png.
# What cannot be installed is reported in a loud SKIPPED banner and the script exits 0; it
# never passes silently. Tools go under $MBL_REPLAY_TOOLS (default ~/.cache/mindartc-replay-tools).
set -u
cd "$(dirname "$0")/.." || exit 2
TOOLS=${MBL_REPLAY_TOOLS:-$HOME/.cache/mindartc-replay-tools}
CHROMIUM=/usr/bin/chromium
skip() {
    echo "!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!"
    echo "!!! SKIPPED: replay browser test: $*"
    echo "!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!"
    exit 0
}
if [ ! -x "$CHROMIUM" ]; then
    if command -v apt-get >/dev/null; then
        { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium; } >/dev/null 2>&1
    fi
    [ -x "$CHROMIUM" ] || skip "$CHROMIUM is missing and \`apt-get install chromium\` failed"
fi
command -v node >/dev/null && command -v npm >/dev/null || skip "node/npm are not installed"
if [ ! -d "$TOOLS/node_modules/playwright-core" ]; then
    mkdir -p "$TOOLS"
    (cd "$TOOLS" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 timeout 300 npm install --no-audit --no-fund --silent playwright-core@1 >/dev/null 2>&1) ||
        skip "\`npm install playwright-core\` failed"
fi
cargo build --locked --quiet --bin mindartc || { echo "FAIL replay: cargo build"; exit 1; }
BIN=target/debug/mindartc
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

# The seeded forager run the assertions are about.
"$BIN" run examples/forager.mbl --robots 4 --seed 7 --until 300s \
    --trace "$WORK/forager.jsonl" --html "$WORK/forager.html" >/dev/null ||
    { echo "FAIL replay: run --html"; exit 1; }
"$BIN" replay "$WORK/forager.jsonl" -o "$WORK/forager2.html" ||
    { echo "FAIL replay: replay"; exit 1; }
cmp -s "$WORK/forager.html" "$WORK/forager2.html" ||
    { echo "FAIL replay: \`run --html\` and \`replay\` of its trace differ"; exit 1; }
# A verify counterexample, replayed on the scripted port, in the same viewer.
"$BIN" verify examples/hazards/e0302_fail.mbl --horizon 3s --out "$WORK/cex" >/dev/null 2>&1
"$BIN" run examples/hazards/e0302_fail.mbl --script "$WORK/cex/E0302-1.toml" \
    --trace "$WORK/cex.jsonl" --html "$WORK/cex.html" >/dev/null 2>&1 ||
    { echo "FAIL replay: run --script --html"; exit 1; }
# Scale: 100 robots for one simulated hour (no targets, so the run goes to the cap).
if [ "${REPLAY_SCALE:-1}" != 0 ]; then
    nice -n 10 "$BIN" run examples/forager.mbl --robots 100 --set targets.count=0 --until 3600s \
        --html "$WORK/big.html" >/dev/null || { echo "FAIL replay: the 100-robot run"; exit 1; }
fi

NODE_PATH="$TOOLS/node_modules" node replay/browser.js "$WORK" "$CHROMIUM" "${1:-}"
