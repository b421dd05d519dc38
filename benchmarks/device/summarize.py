#!/usr/bin/env python3
"""The summary of a device check (benchmarks/device/check.sh): reads what the steps wrote
in the output folder and writes summary.md and summary.json there. Standard library only.

  summarize.py OUTPUT_DIR
"""
import glob
import json
import math
import os
import re
import sys
import xml.etree.ElementTree as ElementTree


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def clean(x):
    """JSON without NaN / infinity (as null)."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: clean(v) for k, v in x.items()}
    if isinstance(x, list):
        return [clean(v) for v in x]
    return x


def fmt(x, digits=2):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    return f"{x:.{digits}f}"


def times(x):
    text = fmt(x)
    return text if text == "–" else text + "×"


def steps(out):
    rows = []
    try:
        with open(os.path.join(out, "steps.tsv")) as f:
            for line in f.read().splitlines():
                name, status, seconds, budget, log, note = (line.split("\t") + [""] * 6)[:6]
                rows.append({"step": name, "status": status, "seconds": int(seconds or 0), "budget_s": int(budget or 0),
                             "log": log, "note": note})
    except OSError:
        pass
    return rows


def environment(out):
    env = {}
    try:
        with open(os.path.join(out, "check.env")) as f:
            for line in f.read().splitlines():
                key, _, value = line.partition("=")
                env[key] = value
    except OSError:
        pass
    return env


def device(out):
    j = read_json(os.path.join(out, "devices.json"))
    if not j:
        return None
    d = next((d for d in j["devices"] if d["index"] == j["selected"]), None)
    if d is None:
        return None
    coop = d.get("cooperative_matrix", {})
    return {"name": d["name"], "type": d["type"], "driver": f"{d['driver_name']} {d['driver_info']}".strip(),
            "vulkan": d["api_version"], "device_local_gib": round(d["device_local_bytes"] / 2**30, 1),
            "subgroup_size": d["subgroup"]["size"],
            "subgroup_range": [d["subgroup"]["min"], d["subgroup"]["max"]],
            "subgroup_size_control": d["subgroup"]["size_control"],
            "shader_float16": d["shader_float16"], "storage_buffer_16bit": d["storage_buffer_16bit"],
            "cooperative_matrix": {"nv": coop.get("nv"), "khr": coop.get("khr"), "api": coop.get("api"),
                                   "apis": coop.get("apis"),
                                   "shapes": [f"{s['m']}x{s['n']}x{s['k']} {s['a']}*{s['b']}+{s['c']}->{s['result']} "
                                              f"({s['scope']}, {s['api']})" for s in coop.get("shapes", [])]},
            "kernels": d.get("kernels"), "gemm_load_probe": d.get("gemm_load_probe"),
            "max_shared_memory": d.get("max_shared_memory")}


def tests(out):
    suites = []
    for path in sorted(glob.glob(os.path.join(out, "tests", "*.xml"))):
        try:
            root = ElementTree.parse(path).getroot()
        except (OSError, ElementTree.ParseError):
            suites.append({"suite": os.path.basename(path)[:-4], "error": "no readable XML (crashed or out of time?)"})
            continue
        failed = [f"{c.get('classname')}.{c.get('name')}" for c in root.iter("testcase") if c.find("failure") is not None]
        suites.append({"suite": os.path.basename(path)[:-4], "tests": int(root.get("tests", 0)),
                       "failures": int(root.get("failures", 0)), "errors": int(root.get("errors", 0)),
                       "disabled": int(root.get("disabled", 0)), "seconds": float(root.get("time", "0").rstrip("s") or 0),
                       "failed": failed[:20]})
    # A suite that never wrote its XML (crash, time out) still counts.
    for log in sorted(glob.glob(os.path.join(out, "logs", "*_tests.log"))):
        name = os.path.basename(log)[:-4]
        if not any(s["suite"] == name for s in suites):
            suites.append({"suite": name, "error": "no XML result (crashed or out of time; see logs/" + name + ".log)"})
    return suites


def verify(out):
    runs = []
    for path in sorted(glob.glob(os.path.join(out, "verify", "*.txt")), key=os.path.getmtime):  # in run order
        with open(path, errors="replace") as f:
            text = f.read()
        lines = [x for x in text.splitlines() if x.strip()]
        verdict = next((x.split()[0].rstrip(":") for x in reversed(lines)
                        if re.match(r"^(PASS|FAIL|OUTSIDE|TIMEOUT)\b", x)), None)
        worst = None
        for x in lines:
            m = re.match(r"^\S+/\S+\s+(\S+)\s+(\S+)\s+(ok|FAIL|above)$", x)
            if m:
                try:
                    worst = max(worst or 0.0, float(m.group(1)))
                except ValueError:
                    pass
        runs.append({"kernels": os.path.basename(path)[:-4], "result": verdict or "ERROR", "max_abs_err": worst,
                     "file": os.path.relpath(path, out)})
    return runs


def bench(out):
    runs = []
    for path in sorted(glob.glob(os.path.join(out, "bench", "*.json"))):
        j = read_json(path)
        if not j or not j.get("runs"):
            continue
        dtype = j["weights"]["dtype"] if j["weights"]["dtype"] == j.get("kv_dtype") else \
            f"{j['weights']['dtype']}/{j.get('kv_dtype')}"
        for i, r in enumerate(j["runs"]):
            size = r.get("size", j["size"])
            frame_ms = []
            csv = r.get("csv") or path[:-5] + ".csv"
            if not os.path.isfile(csv):
                csv = os.path.join(os.path.dirname(path), os.path.basename(csv))
            if os.path.isfile(csv):
                with open(csv) as f:
                    rows = [x.split(",") for x in f.read().splitlines()[1:] if x]
                frame_ms = [float(x[1]) for x in sorted(rows, key=lambda x: int(x[0]))]
            rest = frame_ms[1:]
            ops = r.get("ops", [])
            runs.append({"size": f"{size['height']}x{size['width']}", "mode": r["mode"], "dtype": dtype,
                         "frames": r["frames"], "frames_requested": r.get("frames_requested"),
                         "time_limited": r.get("time_limited", False), "fps": r["fps"],
                         "fps_without_frame0": len(rest) / (sum(rest) / 1e3) if rest and sum(rest) > 0 else None,
                         "latency_p50_ms": r["latency_ms"]["p50"], "first_frame_ms": r.get("time_to_first_frame_ms"),
                         "weights_load_s": j["weights"].get("load_s"),
                         "peak_device_mib": r.get("peak_device_memory_bytes", 0) / 2**20,
                         "dispatches_per_frame": sum(o.get("dispatches_per_frame", 0) for o in ops),
                         "top_ops": [{"op": o["op"], "share": o["share"], "ms_per_frame": o["ms_per_frame"]}
                                     for o in ops[:5]],
                         "kernels": j.get("kernels"), "device": j.get("device"), "file": os.path.relpath(path, out)})
    order = {"stream-causal": 0, "stream-window": 1, "batch": 2}
    runs.sort(key=lambda x: (int(x["size"].split("x")[0]), order.get(x["mode"], 9), x["dtype"]))
    return runs


def coopmat(out, verify_runs, official_runs):
    """coopmat=nv and coopmat=khr side by side: verify, the bench run, and the official FPS
    of the same size and mode (every precision it ran)."""
    rows = []
    for path in sorted(glob.glob(os.path.join(out, "coopmat", "*.json"))):
        api = os.path.basename(path)[:-5]
        j = read_json(path)
        v = next((x for x in verify_runs if x["kernels"] == f"coopmat_{api}"), None)
        row = {"api": api, "verify": v["result"] if v else None, "verify_max_abs_err": v["max_abs_err"] if v else None,
               "runs": []}
        for r in (j or {}).get("runs", []):
            size = r.get("size", j["size"])
            size_text = f"{size['height']}x{size['width']}"
            ofps = {o["precision"]: o["official_fps"] for o in (official_runs or [])
                    if o["size"] == size_text and o["mode"] == r["mode"] and not o["official_error"]}
            row["runs"].append({"size": size_text, "mode": r["mode"], "frames": r["frames"], "fps": r["fps"],
                                "latency_p50_ms": r["latency_ms"]["p50"], "official_fps": ofps,
                                "kernels": j.get("kernels")})
        rows.append(row)
    return rows


def official(out):
    j = read_json(os.path.join(out, "official", "compare.json"))
    if not j:
        return None
    rows = []
    for r in j.get("runs", []):
        o = r.get("official", {})
        row = {"size": f"{r['size'][0]}x{r['size'][1]}", "mode": r["mode"], "precision": r["precision"],
               "frames": r.get("frames"), "time_limited": r.get("time_limited"), "official_fps": o.get("fps"),
               "official_fps_without_frame0": o.get("fps_without_frame0"), "official_error": o.get("error"),
               "check": None if not r.get("check") else ("PASS" if r["check"].get("passed") else "FAIL")}
        for label, e in (r.get("engine") or {}).items():
            row[f"engine_{label}_fps"] = e.get("fps")
            row[f"ratio_engine_{label}"] = (r.get("ratios") or {}).get(label, {}).get("fps")
            row[f"ratio_engine_{label}_without_frame0"] = (r.get("ratios") or {}).get(label, {}).get("fps_without_frame0")
        rows.append(row)
    return {"torch": j.get("torch"), "load_s": j.get("official_load_s"), "runs": rows}


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    env = environment(out)
    s = {"steps": steps(out), "check": env, "device": device(out), "tests": tests(out), "verify": verify(out),
         "bench": bench(out), "official": official(out)}
    s["coopmat"] = coopmat(out, s["verify"], (s["official"] or {}).get("runs"))
    s["passed"] = all(x["status"] in ("pass", "skipped") for x in s["steps"])
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(clean(s), f, indent=2)

    md = []
    d = s["device"]
    md.append(f"# Device check: {d['name'] if d else 'no device'}{' (quick)' if env.get('quick') == '1' else ''}")
    md.append("")
    md.append(f"Overall: **{'PASS' if s['passed'] else 'FAIL'}**; wall time {env.get('wall_s', '?')} s of a "
              f"{env.get('budget_s', '?')} s budget (budget scale {env.get('budget_scale', '1')}).")
    md.append("")
    if d:
        coop = d["cooperative_matrix"]
        md.append(f"- device: {d['name']} ({d['type']}), driver {d['driver']}, Vulkan {d['vulkan']}, "
                  f"{d['device_local_gib']} GiB device-local")
        md.append(f"- subgroup size {d['subgroup_size']} (range {d['subgroup_range'][0]}–{d['subgroup_range'][1]}, "
                  f"size control {'yes' if d['subgroup_size_control'] else 'no'}); shaderFloat16 "
                  f"{'yes' if d['shader_float16'] else 'no'}, 16-bit storage {'yes' if d['storage_buffer_16bit'] else 'no'}")
        md.append(f"- cooperative matrix: NV {'yes' if coop['nv'] else 'no'}, KHR {'yes' if coop['khr'] else 'no'}"
                  + (f", in use: {coop['api']}" if coop.get("api") else "")
                  + (f"; shapes: {', '.join(coop['shapes'])}" if coop["shapes"] else ""))
        for api, a in (coop.get("apis") or {}).items():
            if a.get("enabled") or a.get("usable_shapes"):  # only the extensions the device offers
                md.append(f"  - {api}: self-test {a['self_test']['state']} ({a['self_test']['detail']})"
                          + (f"; not used: {a['problem']}" if a.get("problem") else ""))
        if d["kernels"]:
            md.append("- kernel policy: " + " ".join(f"{k}={v}" for k, v in d["kernels"].items()))
        probe = d.get("gemm_load_probe") or {}
        if probe.get("detail"):
            md.append(f"- CPU GEMM loads: {probe['detail']}; texel fetches {'used' if probe.get('texel_faster') else 'not used'}")
    md.append(f"- validation layer: {env.get('validation', '?')}")
    md.append(f"- settings: {env.get('config', '?')} architecture, sizes {env.get('sizes', '?')}, {env.get('frames', '?')} "
              f"frames per run, {env.get('settings', '?')}")
    md.append("")
    md.append("| step | status | time s | budget s | note |")
    md.append("|---|---|---|---|---|")
    for x in s["steps"]:
        md.append(f"| {x['step']} | {x['status']} | {x['seconds']} | {x['budget_s']} | {x['note']} |")
    if s["tests"]:
        md.append("")
        md.append("| test suite | tests | failures | s | failed |")
        md.append("|---|---|---|---|---|")
        for t in s["tests"]:
            if "error" in t:
                md.append(f"| {t['suite']} | – | – | – | {t['error']} |")
            else:
                md.append(f"| {t['suite']} | {t['tests']} | {t['failures'] + t['errors']} | {t['seconds']:.1f} | "
                          f"{', '.join(t['failed'])} |")
    if s["verify"]:
        md.append("")
        md.append("| verify (kernels) | result | largest abs error |")
        md.append("|---|---|---|")
        for v in s["verify"]:
            err = "–" if v["max_abs_err"] is None else f"{v['max_abs_err']:.3g}"
            md.append(f"| {v['kernels']} | {v['result']} | {err} |")
    if s["bench"]:
        md.append("")
        md.append("| size | mode | dtype | frames | FPS | FPS 1.. | p50 ms | first frame ms | peak MiB | dispatches | top ops |")
        md.append("|---|---|---|---|---|---|---|---|---|---|---|")
        for b in s["bench"]:
            frames = f"{b['frames']}" + (f" of {b['frames_requested']} (time limit)" if b["time_limited"] else "")
            top = ", ".join(f"{o['op']} {100 * o['share']:.0f}%" for o in b["top_ops"][:3])
            md.append(f"| {b['size']} | {b['mode']} | {b['dtype']} | {frames} | {fmt(b['fps'], 3)} | "
                      f"{fmt(b['fps_without_frame0'], 3)} | {fmt(b['latency_p50_ms'], 1)} | {fmt(b['first_frame_ms'], 0)} | "
                      f"{b['peak_device_mib']:.0f} | {b['dispatches_per_frame']:.0f} | {top} |")
    if s["coopmat"]:
        md.append("")
        md.append("| coopmat | verify | largest abs error | size | mode | frames | FPS | p50 ms | official FPS |")
        md.append("|---|---|---|---|---|---|---|---|---|")
        for c in s["coopmat"]:
            err = "–" if c["verify_max_abs_err"] is None else f"{c['verify_max_abs_err']:.3g}"
            for r in c["runs"] or [{"size": "–", "mode": "–", "frames": "–", "fps": None, "latency_p50_ms": None,
                                    "official_fps": {}}]:
                off = ", ".join(f"{p} {fmt(f, 3)}" for p, f in r["official_fps"].items()) or "–"
                md.append(f"| {c['api']} | {c['verify'] or '–'} | {err} | {r['size']} | {r['mode']} | {r['frames']} | "
                          f"{fmt(r['fps'], 3)} | {fmt(r['latency_p50_ms'], 1)} | {off} |")
    o = s["official"]
    if o:
        t = o.get("torch") or {}
        md.append("")
        md.append(f"Official code: PyTorch {t.get('version')} on {t.get('device_name')} (CUDA {t.get('cuda')}); model "
                  f"built and loaded in {fmt(o.get('load_s'), 1)} s.")
        md.append("")
        md.append("| size | mode | official | frames | official FPS | engine f32 FPS | f32 / official | engine f16 FPS | "
                  "f16 / official | check |")
        md.append("|---|---|---|---|---|---|---|---|---|---|")
        for r in o["runs"]:
            off = fmt(r["official_fps"], 3) if not r["official_error"] else "failed: " + r["official_error"][:80]
            frames = f"{r['frames']}" + (" (time limit)" if r["time_limited"] else "")
            md.append(f"| {r['size']} | {r['mode']} | {r['precision']} | {frames} | {off} | {fmt(r.get('engine_f32_fps'), 3)} | "
                      f"{times(r.get('ratio_engine_f32'))} | {fmt(r.get('engine_f16_fps'), 3)} | "
                      f"{times(r.get('ratio_engine_f16'))} | {r['check'] or '–'} |")
    elif any(x["step"] == "official" for x in s["steps"]):
        note = next(x["note"] for x in s["steps"] if x["step"] == "official")
        md.append("")
        md.append(f"Official comparison: {note or 'no results (see logs/official.log)'}.")
    md.append("")
    md.append("Files: devices.txt / devices.json, tests/*.xml, verify/*.txt, bench/*.json (+ .csv, .log), coopmat/*.json, "
              "official/compare.json, logs/, steps.tsv.")
    with open(os.path.join(out, "summary.md"), "w") as f:
        f.write("\n".join(md) + "\n")


if __name__ == "__main__":
    main()
