// decode.js — the embedded streams back into numbers: base64 (atob) to bytes, bytes to
// LEB128 varints, zigzag to signed (the inverse of runtime/src/replay/encode.rs).
"use strict";

function b64Bytes(text) {
  const bin = atob(text || "");
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}

// Every varint of the bytes, as doubles (exact up to 2^53, far beyond any value here).
function varints(bytes) {
  let n = 0;
  for (let i = 0; i < bytes.length; i++) if (bytes[i] < 128) n++;
  const out = new Float64Array(n);
  let v = 0, mul = 1, k = 0;
  for (let i = 0; i < bytes.length; i++) {
    const b = bytes[i];
    v += (b & 127) * mul;
    if (b < 128) { out[k++] = v; v = 0; mul = 1; } else { mul *= 128; }
  }
  return out;
}

function unzig(u) {
  return u % 2 === 1 ? -(u + 1) / 2 : u / 2;
}

function decodeStream(text) {
  return varints(b64Bytes(text));
}

// The last index i with a[i] <= x in a sorted array (-1 when x precedes all).
function lastAtOrBefore(a, x) {
  let lo = 0, hi = a.length - 1, r = -1;
  while (lo <= hi) {
    const m = (lo + hi) >> 1;
    if (a[m] <= x) { r = m; lo = m + 1; } else { hi = m - 1; }
  }
  return r;
}
