#!/usr/bin/env bash
# The GPU check: on a machine with a GPU, one run of a few minutes that answers the open speed questions
# (does the estimate's cost stay flat as the radius grows, do depth mips pay, what half resolution and
# accumulation cost) and writes them to one JSON file.
#
#     tools/gpu-check.sh [BIN] [OUT.json] [--quick]
#
# BIN is a built ao-viewer (default target/release/ao-viewer; build it beforehand, the check builds
# nothing). OUT (default gpu-check.json) gets one object: the adapter and the timing it used (GPU
# timestamps where the adapter has them), then one record per configuration and round from
# `ao-viewer bench builtin --json` at 1920x1080: every method (alchemy, vo, hbao, gtao), full and half
# resolution, r = 0.15 and 15 (scene units; the built-in room is about 17 across), depth mips off and on,
# accumulation off and on, two rounds that alternate the configurations, and a summary: per method and
# resolution, the AO time at r = 15 over r = 0.15, and with depth mips over without at r = 15. --quick is the same at 320x180
# with three frames, to try the script on a machine without a GPU.
# The script fails, saying why, when the adapter is a software one (llvmpipe, lavapipe, SwiftShader,
# WARP) unless --quick is given: numbers from it answer nothing about a GPU.
set -euo pipefail
bin="target/release/ao-viewer"
out="gpu-check.json"
quick=0
positional=()
for a in "$@"; do
    case "$a" in
        --quick) quick=1 ;;
        *) positional+=("$a") ;;
    esac
done
[ "${#positional[@]}" -ge 1 ] && bin="${positional[0]}"
[ "${#positional[@]}" -ge 2 ] && out="${positional[1]}"
[ -x "$bin" ] || { echo "gpu-check: $bin is not an executable ao-viewer (build it first: cargo build --release)" >&2; exit 2; }

size=1920x1080 frames=15 rounds=2
[ "$quick" = 1 ] && { size=320x180; frames=3; rounds=1; }

lines="$(mktemp)"
trap 'rm -f "$lines"' EXIT
start=$(date +%s)
"$bin" bench builtin --json --size "$size" --frames "$frames" --rounds "$rounds" \
    --set method=alchemy,vo,hbao,gtao \
    --set half_resolution=false,true \
    --set radius=0.15,15 \
    --set depth_mips=false,true \
    --set temporal=off,accumulate \
    > "$lines"
seconds=$(( $(date +%s) - start ))

python3 - "$lines" "$out" "$size" "$seconds" "$quick" <<'EOF'
import json, sys
lines, out, size, seconds, quick = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), sys.argv[5] == "1"
records = [json.loads(l) for l in open(lines) if l.strip().startswith("{")]
if not records:
    sys.exit("gpu-check: bench wrote no JSON lines")
adapter = records[0].get("adapter", "")
timing = records[0].get("timing", "")
software = any(s in adapter.lower() for s in ("llvmpipe", "lavapipe", "swiftshader", "warp", "software"))
if software and not quick:
    sys.exit(f"gpu-check: the adapter is a software one ({adapter}); run it where a GPU is, or with --quick to try the script")
# The answers, from the medians over rounds of the AO time (`ao_ms`) of each configuration: how the
# cost grows from r = 0.15 to 15 (mips off, accumulation off), and what depth mips change at r = 15.
from statistics import median
def key(r):
    p = r["params"]
    return (p["method"], p["half_resolution"], p["radius"], p["depth_mips"], p["temporal"])
times = {}
for r in records:
    times.setdefault(key(r), []).append(r["ao_ms"])
ms = {k: median(v) for k, v in times.items()}
summary = []
for (method, half, radius, mips, temporal), t in sorted(ms.items()):
    if radius != 0.15 or mips or temporal != "off":
        continue
    wide = ms.get((method, half, 15.0, False, "off"))
    wide_mips = ms.get((method, half, 15.0, True, "off"))
    summary.append({
        "method": method, "half_resolution": half, "ao_ms_r0.15": t, "ao_ms_r15": wide,
        "r15_over_r0.15": wide / t if wide and t else None,
        "ao_ms_r15_mips": wide_mips, "mips_over_none_r15": wide_mips / wide if wide_mips and wide else None,
    })
json.dump({"adapter": adapter, "timing": timing, "size": size, "seconds": seconds, "quick": quick, "summary": summary, "records": records}, open(out, "w"), indent=1)
for s in summary:
    print(f"{s['method']:8} half={str(s['half_resolution']):5}  r 0.15 -> 15: x{s['r15_over_r0.15'] or float('nan'):.2f}  mips at r 15: x{s['mips_over_none_r15'] or float('nan'):.2f}")
print(f"gpu-check: {len(records)} records from {adapter} ({timing}) in {seconds} s -> {out}")
EOF
