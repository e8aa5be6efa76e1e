#!/usr/bin/env python3
"""The glTF corpus check behind docs/gltf-support.md.

    python3 tools/gltf_corpus.py BIN CORPUS OUT [--sheet MODEL,MODEL,...]

Renders every model file of a sample corpus kept outside the repository, laid out as the Khronos sample
models are (CORPUS/Models/<model>/<variant>/<file>.gltf|glb), plus meshopt variants made with gltfpack in
CORPUS/Models-meshopt/<model>/<model>.glb (`gltfpack -i in.gltf -o out.glb -cc`), with the ao-viewer
binary BIN. Each compressed or quantized variant is compared with its uncompressed twin (the glTF,
glTF-Binary or glTF-Embedded variant) at the twin's camera and AO parameters: triangle count, agreement of
the pixels geometry covers (depth view), and the AO view's RMSE. Writes OUT/results.json (one record per
file), OUT/tables.md (the tables of the doc) and, with --sheet, OUT/sheet.png: each named model's reference
screenshot beside its lit render, for looking at. Needs numpy and pillow.
"""
import json, os, subprocess, sys, time
import numpy as np
from PIL import Image, ImageDraw

BIN, ROOT, OUT = sys.argv[1], sys.argv[2], sys.argv[3]
SHEET = sys.argv[sys.argv.index("--sheet") + 1].split(",") if "--sheet" in sys.argv else []
SIZE = "320x240"
TWINS = ("glTF", "glTF-Binary", "glTF-Embedded")
COMPRESSED = ("glTF-Draco", "glTF-Quantized", "meshopt", "glTF-KTX-BasisU", "glTF-KTX2-Basisu")
os.makedirs(OUT, exist_ok=True)

def files():
    out = []
    for model in sorted(os.listdir(f"{ROOT}/Models")):
        d = f"{ROOT}/Models/{model}"
        if not os.path.isdir(d):
            continue
        for variant in sorted(os.listdir(d)):
            vd = f"{d}/{variant}"
            if not os.path.isdir(vd):
                continue
            for f in sorted(os.listdir(vd)):
                if f.endswith((".gltf", ".glb")):
                    out.append((model, variant, f"{vd}/{f}"))
        m = f"{ROOT}/Models-meshopt/{model}/{model}.glb"
        if os.path.exists(m):
            out.append((model, "meshopt", m))
    return out

def render(path, view, key, extra):
    png = f"{OUT}/{key}.{view}.png"
    t = time.time()
    p = subprocess.run([BIN, "render", path, "-o", png, "--view", view, "--size", SIZE] + extra, capture_output=True, text=True, timeout=600)
    line = next((l for l in reversed(p.stdout.splitlines()) if l.startswith("{")), None)
    if p.returncode != 0 or line is None:
        err = (p.stderr.strip().splitlines() or ["(no message)"])[-1]
        return None, err, time.time() - t
    return json.loads(line), png, time.time() - t

def load(png):
    return np.asarray(Image.open(png).convert("L"), dtype=np.float64) / 255.0

results = []
twins = {}
for model, variant, path in files():
    key = f"{model}.{variant}.{os.path.basename(path)}".replace(" ", "_")
    twin = twins.get(model)
    extra = []
    if variant in COMPRESSED and twin:
        cam = twin["json"]["camera"]
        toml = f"{OUT}/{model}.camera.toml"
        with open(toml, "w") as fh:
            fh.write(f"eye = {cam['eye']}\ntarget = {cam['target']}\nup = {cam['up']}\nfov_y_deg = {cam['fov_y_deg']}\n")
            if cam.get("near"): fh.write(f"near = {cam['near']}\n")
            if cam.get("far"): fh.write(f"far = {cam['far']}\n")
            if cam.get("projection") == "orthographic":
                fh.write(f"projection = \"orthographic\"\northo_height = {cam['ortho_height']}\n")
        preset = f"{OUT}/{model}.preset.toml"
        with open(preset, "w") as fh:
            for k, v in twin["json"]["params"].items():
                fh.write(f"{k} = {json.dumps(v)}\n")
        extra = ["--camera", toml, "--preset", preset]
    j, png, secs = render(path, "ao", key, extra)
    row = {"model": model, "variant": variant, "file": os.path.relpath(path, ROOT), "seconds": round(secs, 1)}
    if j is None:
        row.update(status="refused", message=png)
    else:
        row.update(status="rendered", triangles=j["triangles"], skipped=j["skipped"], loaded=j["loaded"])
        dj, dpng, _ = render(path, "depth", key, extra)
        if variant in TWINS:
            if model not in twins:
                twins[model] = {"json": j, "ao": png, "depth": dpng if dj else None, "variant": variant, "triangles": j["triangles"]}
        elif twin and variant in COMPRESSED:
            row["twin"] = twin["variant"]
            row["twin_triangles"] = twin["triangles"]
            a, b = load(twin["ao"]), load(png)
            row["ao_rmse"] = float(np.sqrt(np.mean((a - b) ** 2)))
            if dj and twin["depth"]:
                da, db = load(twin["depth"]) > 0, load(dpng) > 0
                row["coverage_agreement"] = float(np.mean(da == db))
    results.append(row)
    print(json.dumps(row), flush=True)
with open(f"{OUT}/results.json", "w") as fh:
    json.dump(results, fh, indent=1)

# The doc's tables: every file's outcome by model, then each compressed variant against its twin.
lines = ["| model | variants rendered | refused (message) |", "|---|---|---|"]
for model in sorted({r["model"] for r in results}):
    rows = [r for r in results if r["model"] == model]
    ok = ", ".join(r["variant"] for r in rows if r["status"] == "rendered")
    bad = "; ".join(f'{r["variant"]}: {r["message"].split(": ", 1)[-1].replace(ROOT, "CORPUS")[:200]}' for r in rows if r["status"] != "rendered")
    lines.append(f"| {model} | {ok} | {bad} |")
lines += ["", "| model | variant | triangles (twin) | coverage agreement | AO RMSE |", "|---|---|---|---|---|"]
for r in results:
    if "twin" in r:
        lines.append(f'| {r["model"]} | {r["variant"]} | {r["triangles"]} ({r["twin_triangles"]}) | {r.get("coverage_agreement", float("nan")):.4f} | {r["ao_rmse"]:.4f} |')
with open(f"{OUT}/tables.md", "w") as fh:
    fh.write("\n".join(lines) + "\n")

if SHEET:
    W, H = 320, 240
    sheet = Image.new("RGB", (2 * W, len(SHEET) * (H + 16)), "white")
    draw = ImageDraw.Draw(sheet)
    for i, model in enumerate(SHEET):
        d = f"{ROOT}/Models/{model}"
        src = next((f"{d}/{v}/{f}" for v in TWINS if os.path.isdir(f"{d}/{v}") for f in sorted(os.listdir(f"{d}/{v}")) if f.endswith((".gltf", ".glb"))), None)
        shots = f"{d}/screenshot"
        shot = next((f"{shots}/{f}" for f in sorted(os.listdir(shots))), None) if os.path.isdir(shots) else None
        lit = f"{OUT}/{model}.sheet.lit.png"
        if src:
            subprocess.run([BIN, "render", src, "-o", lit, "--view", "lit", "--size", f"{W}x{H}"], capture_output=True)
        y = i * (H + 16)
        draw.text((4, y + 2), f"{model}: reference screenshot | ao-viewer lit", fill="black")
        for k, p in enumerate((shot, lit)):
            if p and os.path.exists(p):
                im = Image.open(p).convert("RGB")
                im.thumbnail((W, H))
                sheet.paste(im, (k * W, y + 16))
    sheet.save(f"{OUT}/sheet.png")
