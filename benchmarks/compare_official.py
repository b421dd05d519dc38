#!/usr/bin/python3
"""Time the official LongStream PyTorch implementation and this engine side by side.

Both run the same weight file, the same synthetic frames (the pattern of
longstream-bench), the same keyframe schedule and the same protocol settings; the
script prints both FPS figures and their ratio, and (unless --no-check) checks that
the engine reproduces the official outputs of this very run with `longstream verify`.

The official code is imported at run time from a checkout the user gives
(--official, github.com/3DAgentWorld/LongStream); nothing of it is part of this
project. It needs Debian's python3-torch and python3-numpy (run with /usr/bin/python3).

Example:
  /usr/bin/python3 benchmarks/compare_official.py --official /tmp/longstream-official \\
      --weights ../shared/golden/tiny_weights.safetensors --input-size 56x70 --frames 20 \\
      --mode stream-causal --refresh 3 --keyframe-stride 4 --window 5 --threads 2 \\
      --bench build/benchmarks/longstream-bench
"""
import argparse
import json
import os
import re
import struct
import subprocess
import sys
import tempfile
import time
import types
from functools import partial


def fail(message):
    print("compare_official: error: " + message, file=sys.stderr)
    sys.exit(1)


def parse_args():
    p = argparse.ArgumentParser(description="Official PyTorch LongStream vs this engine: FPS on the same weights, "
                                            "inputs and settings, and an output agreement check.")
    p.add_argument("--official", required=True, help="checkout of github.com/3DAgentWorld/LongStream")
    p.add_argument("--weights", required=True, help="W.safetensors with official key names and a `config` metadata entry")
    p.add_argument("--frames", type=int, default=20)
    p.add_argument("--input-size", dest="size", default="56x70", help="model input HxW, multiples of the patch size")
    p.add_argument("--size", dest="old_size", default=None, help=argparse.SUPPRESS)
    p.add_argument("--mode", default="stream-causal", choices=["stream-causal", "stream-window", "batch"])
    p.add_argument("--refresh", type=int, default=None, help="keyframes per segment, 0 = never (default: the config's)")
    p.add_argument("--keyframe-stride", type=int, default=None, help="default: the config's")
    p.add_argument("--window", type=int, default=None, help="stream-window cache window in frames (default: the config's)")
    p.add_argument("--threads", type=int, default=os.cpu_count(), help="CPU threads for PyTorch (and lavapipe)")
    p.add_argument("--bench", required=True, help="the engine's longstream-bench binary")
    p.add_argument("--cli", default=None, help="the engine's longstream binary for the check "
                                               "(default: ../cli/longstream next to --bench's folder)")
    p.add_argument("--engine-args", default="", help="extra longstream-bench options, e.g. \"--device 0\"")
    p.add_argument("--poses-only", action="store_true", help="skip the depth and point heads in both")
    p.add_argument("--no-check", action="store_true", help="skip the output agreement check")
    p.add_argument("--json", default=None, help="also write the figures as JSON")
    a = p.parse_args()
    if a.old_size is not None:  # renamed as in longstream-bench, where --size would read as run's long side
        fail("--size is now --input-size HxW (the model input size)")
    m = re.fullmatch(r"(\d+)x(\d+)", a.size)
    if not m:
        fail("--input-size must be HxW, e.g. 56x70")
    a.height, a.width = int(m.group(1)), int(m.group(2))
    if a.frames < 1:
        fail("--frames must be >= 1")
    return a


# --- prerequisites --------------------------------------------------------------------------

def check_official_checkout(path):
    marker = os.path.join(path, "longstream", "models", "longstream.py")
    if not os.path.isfile(marker):
        fail(f"--official {path}: not a checkout of github.com/3DAgentWorld/LongStream "
             f"({marker} is missing); clone it and pass its path")


def import_numeric_libraries(threads):
    # OpenBLAS reads its thread count when loaded, i.e. on the torch import.
    os.environ.setdefault("OPENBLAS_NUM_THREADS", str(threads))
    os.environ.setdefault("OMP_NUM_THREADS", str(threads))
    try:
        import numpy
        import torch
    except ImportError as e:
        fail(f"{e}: the official implementation needs PyTorch and NumPy; on Debian "
             f"`apt-get install python3-torch python3-numpy libopenblas0-pthread` and run this with /usr/bin/python3")
    torch.set_num_threads(threads)
    return numpy, torch


# --- safetensors (reader and the small writer the check needs) ------------------------------

_NUMPY_DTYPES = {"F32": "<f4", "F64": "<f8", "F16": "<f2", "I32": "<i4", "I64": "<i8", "U8": "u1"}


def read_safetensors(np, path):
    try:
        with open(path, "rb") as f:
            (header_len,) = struct.unpack("<Q", f.read(8))
            header = json.loads(f.read(header_len))
            data = f.read()
    except (OSError, struct.error, ValueError) as e:
        fail(f"{path}: cannot read a safetensors file ({e})")
    metadata = header.pop("__metadata__", {}) or {}
    tensors = {}
    for name, info in header.items():
        if info["dtype"] not in _NUMPY_DTYPES:
            fail(f"{path}: tensor {name} has unsupported dtype {info['dtype']}")
        begin, end = info["data_offsets"]
        array = np.frombuffer(data[begin:end], dtype=_NUMPY_DTYPES[info["dtype"]]).reshape(info["shape"])
        tensors[name] = array
    return tensors, metadata


def write_safetensors(np, path, tensors, metadata):
    header, blobs, offset = {"__metadata__": metadata}, [], 0
    codes = {np.dtype("<f4"): "F32", np.dtype("<i4"): "I32"}
    for name, array in tensors.items():
        array = np.ascontiguousarray(array)
        raw = array.tobytes()
        header[name] = {"dtype": codes[array.dtype], "shape": list(array.shape), "data_offsets": [offset, offset + len(raw)]}
        blobs.append(raw)
        offset += len(raw)
    text = json.dumps(header).encode()
    text += b" " * (-len(text) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(text)))
        f.write(text)
        for raw in blobs:
            f.write(raw)


# --- building the official model for the file's configuration ------------------------------

# Released architecture, used when a weight file carries no `config` (a converted checkpoint).
RELEASED = {"embed_dim": 1024, "depth": 24, "num_heads": 16, "mlp_ratio": 4.0, "patch_size": 14,
            "pos_embed_img_size": 518, "num_register_tokens": 4, "vit_embed_dim": 1024, "vit_depth": 24,
            "vit_heads": 16, "vit_mlp_ratio": 4, "rel_pose_heads": 16, "rel_pose_trunk_depth": 4,
            "rel_pose_mlp_ratio": 4, "dpt_features": 256, "dpt_out_channels": [256, 512, 1024, 1024],
            "dpt_layers": [4, 11, 17, 23], "model_window_size": 48, "keyframe_stride": 8, "refresh": 4,
            "window_size": 48, "rel_pose_iterations": 4}


def fallback_attention(torch, q, k, v, attn_mask=None, dropout_p=0.0, is_causal=False, scale=None):
    """softmax(q k^T / sqrt(d) + mask) v, for torch builds without F.scaled_dot_product_attention."""
    if is_causal:
        raise NotImplementedError("is_causal is not used by LongStream")
    logits = (q @ k.transpose(-2, -1)) * (scale if scale is not None else q.shape[-1] ** -0.5)
    if attn_mask is not None:
        if attn_mask.dtype == torch.bool:
            logits = logits.masked_fill(~attn_mask, float("-inf"))
        else:
            logits = logits + attn_mask
    weights = logits.softmax(dim=-1)
    if dropout_p > 0:
        weights = torch.nn.functional.dropout(weights, dropout_p)
    return weights @ v


def prepare_official_imports(torch, official):
    """Runtime adaptations so the unmodified official code imports on plain Debian torch."""
    if not hasattr(torch.nn.functional, "scaled_dot_product_attention"):
        torch.nn.functional.scaled_dot_product_attention = partial(fallback_attention, torch)
    if "huggingface_hub" not in sys.modules:
        try:
            import huggingface_hub  # noqa: F401  (used when installed)
        except ImportError:
            # The model class only inherits an (empty) mixin from it; no hub access happens.
            stub = types.ModuleType("huggingface_hub")
            stub.PyTorchModelHubMixin = type("PyTorchModelHubMixin", (), {})
            sys.modules["huggingface_hub"] = stub
    sys.path.insert(0, os.path.abspath(official))


def shrink_hard_coded_sizes(cfg):
    """The official constructors hard-code the released sizes of the ViT, the aggregator and the
    DPT heads; rebind them (same classes, same code paths) to the sizes of this weight file."""
    import longstream.models.longstream as top
    from longstream.utils.vendor.models.components.aggregator import streamaggregator
    from longstream.utils.vendor.models.components.layers import vision_transformer as vt

    def vit_of_this_size(patch_size=14, num_register_tokens=0, **kwargs):
        # Same recipe as the official ViT-L builder, with this file's width, depth and heads.
        return vt.DinoVisionTransformer(patch_size=patch_size, embed_dim=cfg["vit_embed_dim"], depth=cfg["vit_depth"],
                                        num_heads=cfg["vit_heads"], mlp_ratio=cfg["vit_mlp_ratio"],
                                        block_fn=partial(vt.Block, attn_class=vt.MemEffAttention),
                                        num_register_tokens=num_register_tokens, **kwargs)

    streamaggregator.vit_large = vit_of_this_size
    top.STreamAggregator = partial(streamaggregator.STreamAggregator, depth=cfg["depth"], num_heads=cfg["num_heads"],
                                   mlp_ratio=cfg["mlp_ratio"], num_register_tokens=cfg["num_register_tokens"])
    top.DPTHead = partial(top.DPTHead, features=cfg["dpt_features"], out_channels=list(cfg["dpt_out_channels"]),
                          intermediate_layer_idx=list(cfg["dpt_layers"]))


def build_official_model(cfg):
    from longstream.core.model import LongStreamModel
    shrink_hard_coded_sizes(cfg)
    flag = lambda key, default: bool(cfg.get(key, default))  # noqa: E731
    stream_cfg = {
        "img_size": cfg["pos_embed_img_size"], "patch_size": cfg["patch_size"], "embed_dim": cfg["embed_dim"],
        "window_size": cfg["model_window_size"],
        "use_role_embedding": flag("use_role_embedding", False), "enable_scale_token": flag("enable_scale_token", True),
        "disable_keyframe_distinction": flag("disable_keyframe_distinction", True),
        "use_segment_mask": flag("use_segment_mask", False), "enable_camera_head": flag("enable_camera_head", False),
        "use_3d_rope": flag("use_3d_rope", False), "freeze": "none", "use_rel_pose_head": True,
        "rel_pose_head_cfg": {
            "enabled": True, "trunk_depth": cfg["rel_pose_trunk_depth"], "num_heads": cfg["rel_pose_heads"],
            "mlp_ratio": cfg["rel_pose_mlp_ratio"], "pose_mode": cfg.get("rel_pose_mode", "SE3"),
            "trans_act": cfg.get("rel_pose_trans_act", "linear"), "quat_act": cfg.get("rel_pose_quat_act", "linear"),
            "fl_act": cfg.get("rel_pose_fl_act", "relu"),
            "use_global_scale": flag("rel_pose_use_global_scale", False),
            "use_pair_cross_attn": flag("rel_pose_use_pair_cross_attn", False),
            "detach_reference": flag("rel_pose_detach_reference", False),
            "use_precat": flag("rel_pose_use_precat", False),
            "use_kf_role_embed": flag("rel_pose_use_kf_role_embed", False),
        },
    }
    if "rope_freq" in cfg:
        stream_cfg["rope_freq"] = cfg["rope_freq"]
    return LongStreamModel({"longstream_cfg": stream_cfg})


def load_official_weights(torch, model, tensors):
    """Key names as the official loader accepts them: `longstream.…`, `sampler.longstream.…`
    (prefix stripped), or bare names of the inner network (prefix added)."""
    state = {}
    for name, array in tensors.items():
        if name.startswith("sampler.longstream."):
            name = name[len("sampler."):]
        elif not name.startswith("longstream."):
            name = "longstream." + name
        state[name] = torch.from_numpy(array.astype("<f4", copy=True))
    missing, unexpected = model.load_state_dict(state, strict=False)
    if missing:
        fail(f"the weight file lacks {len(missing)} parameters of the official model built for its config "
             f"(first: {missing[0]}); is the config metadata right?")
    if unexpected:
        print(f"note: {len(unexpected)} tensors of the file are not used by the official model "
              f"(first: {unexpected[0]})", file=sys.stderr)


# --- inputs, the timed official run ---------------------------------------------------------

def synthetic_frames(np, frames, height, width):
    """The deterministic moving pattern of longstream-bench (benchmarks/bench_main.cpp), in float32."""
    f = np.float32
    c = np.arange(3, dtype=f)[:, None, None]
    y = np.arange(height, dtype=f)[None, :, None]
    x = np.arange(width, dtype=f)[None, None, :]
    out = np.empty((frames, 3, height, width), dtype=f)
    for s in range(frames):
        phase = f(0.05) * (x + f(2 * s)) + f(0.3) * c
        out[s] = f(0.5) + f(0.4) * np.sin(phase) * np.cos(f(0.07) * (y - f(s)))
    return out


def run_official(torch, model, images, settings):
    """Runs the official procedure once; returns its outputs, the keyframe schedule and the
    wall time of each frame (for batch windows: the window's time shared by its new frames)."""
    from longstream.streaming import refresh as refresh_module
    from longstream.streaming.keyframe_selector import KeyframeSelector
    from longstream.streaming.stream_session import StreamSession

    S = images.shape[1]
    stride = settings["keyframe_stride"]
    is_keyframe, keyframe_indices = KeyframeSelector(min_interval=stride, max_interval=stride, force_first=True,
                                                     mode="fixed").select_keyframes(S, 1)
    rel_pose_cfg = {"num_iterations": settings["iterations"]}
    frame_ms = []

    if settings["mode"] == "batch":
        window_ms = []
        started = {}
        pre = model.register_forward_pre_hook(lambda m, a: started.__setitem__("t", time.perf_counter()))
        post = model.register_forward_hook(lambda m, a, o: window_ms.append(1e3 * (time.perf_counter() - started["t"])))
        t0 = time.perf_counter()
        try:
            out = refresh_module.run_batch_refresh(model, images, is_keyframe, keyframe_indices, "causal",
                                                   keyframe_stride=stride, refresh=settings["refresh"],
                                                   rel_pose_cfg=rel_pose_cfg)
        finally:
            pre.remove()
            post.remove()
        total_s = time.perf_counter() - t0
        step = (settings["refresh"] - 1) * stride
        for b, ms in enumerate(window_ms):  # the official stitching keeps all of window 0, then drops each first frame
            begin, end = b * step, min(b * step + step + 1, S)
            new_frames = (end - begin) - (0 if b == 0 else 1)
            frame_ms += [ms / new_frames] * new_frames
    else:
        class TimedSession(StreamSession):
            def forward_stream(self, images, is_keyframe=None, keyframe_indices=None, record=True):
                t = time.perf_counter()
                result = super().forward_stream(images, is_keyframe, keyframe_indices, record)
                ms = 1e3 * (time.perf_counter() - t)
                if record:
                    frame_ms.append(ms)
                else:  # the refresh keyframe's second pass belongs to that frame
                    frame_ms[-1] += ms
                return result

        mode = "causal" if settings["mode"] == "stream-causal" else "window"
        refresh_module.StreamSession = TimedSession
        t0 = time.perf_counter()
        try:
            out = refresh_module.run_streaming_refresh(model, images, is_keyframe, keyframe_indices, mode,
                                                       window_size=settings["window"], refresh=settings["refresh"],
                                                       rel_pose_cfg=rel_pose_cfg)
        finally:
            refresh_module.StreamSession = StreamSession
        total_s = time.perf_counter() - t0
    return out, is_keyframe, keyframe_indices, frame_ms, total_s


def steady_fps(frame_ms):
    """FPS without frame 0, which carries one-off start-up costs (allocations, kernel setup)."""
    rest = frame_ms[1:]
    return len(rest) / (sum(rest) / 1e3) if rest and sum(rest) > 0 else float("nan")


def percentile(values, p):
    v = sorted(values)
    pos = p / 100 * (len(v) - 1)
    lo = int(pos)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (v[hi] - v[lo]) * (pos - lo)


# --- the engine -------------------------------------------------------------------------------

def engine_environment(threads):
    env = dict(os.environ)
    env.setdefault("LP_NUM_THREADS", str(threads))  # only read by lavapipe (CPU Vulkan)
    return env


def run_engine_bench(args, settings, workdir):
    out_json = os.path.join(workdir, "engine.json")
    out_csv = os.path.join(workdir, "engine.csv")
    cmd = [args.bench, "--model", args.weights, "--input-size", f"{args.height}x{args.width}", "--frames", str(args.frames),
           "--mode", args.mode, "--window", str(settings["window"]), "--refresh", str(settings["engine_refresh"]),
           "--keyframe-stride", str(settings["keyframe_stride"]), "--json", out_json, "--csv", out_csv, "--quiet",
           "--no-timestamps"]  # no GPU timestamp queries: the official side is not profiled either
    if args.poses_only:
        cmd.append("--poses-only")
    cmd += args.engine_args.split()
    print("engine: " + " ".join(cmd), flush=True)
    try:
        result = subprocess.run(cmd, env=engine_environment(args.threads), stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True)
    except OSError as e:
        fail(f"cannot run --bench {args.bench}: {e}")
    if result.returncode != 0:
        fail(f"longstream-bench exited with {result.returncode}:\n{result.stdout}")
    with open(out_json) as f:
        engine = json.load(f)
    with open(out_csv) as f:  # frame,latency_ms,...
        rows = [line.split(",") for line in f.read().splitlines()[1:] if line]
    engine["frame_ms"] = [float(r[1]) for r in sorted(rows, key=lambda r: int(r[0]))]
    return engine


PROCEDURE_NAMES = {"stream-causal": "stream_causal", "stream-window": "stream_window", "batch": "batch_refresh"}


def check_agreement(np, torch, args, settings, images, official, is_keyframe, keyframe_indices, workdir):
    """Writes the inputs and the official outputs as a golden-format IO file and lets
    `longstream verify` rerun the same procedure on the engine and compare every output."""
    from longstream.utils.camera import compose_abs_from_rel

    cli = args.cli or os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(args.bench))), "cli", "longstream")
    if not os.path.isfile(cli):
        fail(f"the check needs the engine's longstream binary ({cli} is missing); pass --cli or --no-check")
    proc = PROCEDURE_NAMES[args.mode]
    as_f32 = lambda t: t.detach().to(torch.float32).numpy()  # noqa: E731
    tensors = {"images": images, "is_keyframe": is_keyframe[0].to(torch.int32).numpy(),
               "keyframe_indices": keyframe_indices[0].to(torch.int32).numpy()}
    rel = official["rel_pose_enc"][0]
    tensors[proc + "/rel_pose_enc"] = as_f32(rel)
    tensors[proc + "/abs_pose_enc"] = as_f32(compose_abs_from_rel(rel, keyframe_indices[0]))
    tensors[proc + "/predicted_scale_factor"] = as_f32(official["predicted_scale_factor"]).reshape(1)
    if not args.poses_only:
        tensors[proc + "/depth"] = as_f32(official["depth"][0, ..., 0])
        tensors[proc + "/depth_conf"] = as_f32(official["depth_conf"][0])
        tensors[proc + "/world_points"] = as_f32(official["world_points"][0])
        tensors[proc + "/world_points_conf"] = as_f32(official["world_points_conf"][0])
    finite = all(np.isfinite(t).all() for k, t in tensors.items() if "/" in k)
    call = (f"{proc}: mode={args.mode} keyframe_stride={settings['keyframe_stride']} "
            f"refresh={settings['refresh']} window_size={settings['window']}")
    io_path = os.path.join(workdir, "official_io.safetensors")
    write_safetensors(np, io_path, tensors, {"procedures": json.dumps({proc: call}),
                                             "generator": "benchmarks/compare_official.py"})
    cmd = [cli, "verify", "--weights", args.weights, "--io", io_path]
    result = subprocess.run(cmd, env=engine_environment(args.threads), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    rows = [line for line in result.stdout.splitlines() if line.startswith(proc + "/")]
    return {"official_outputs_finite": bool(finite), "verify_exit_code": result.returncode,
            "passed": result.returncode == 0 and finite, "rows": rows, "log": result.stdout}


# --- main ------------------------------------------------------------------------------------

def main():
    args = parse_args()
    check_official_checkout(args.official)
    np, torch = import_numeric_libraries(args.threads)
    if not os.path.isfile(args.bench):
        fail(f"--bench {args.bench}: no such file (build the longstream-bench target)")

    tensors, metadata = read_safetensors(np, args.weights)
    cfg = dict(RELEASED)
    if "config" in metadata:
        cfg.update(json.loads(metadata["config"]))
    else:
        print("note: the weight file has no `config` metadata; assuming the released architecture", file=sys.stderr)
    for key in ("image_height", "image_width"):  # only the golden case's default size; any multiple of 14 works
        cfg.pop(key, None)
    patch = cfg["patch_size"]
    if args.height % patch or args.width % patch:
        fail(f"--input-size {args.size}: height and width must be multiples of {patch}")

    settings = {"mode": args.mode, "iterations": int(cfg.get("rel_pose_iterations", 4)),
                "keyframe_stride": args.keyframe_stride or int(cfg["keyframe_stride"]),
                "window": args.window or int(cfg["window_size"])}
    refresh = int(cfg["refresh"]) if args.refresh is None else args.refresh
    settings["engine_refresh"] = refresh
    # The official code has no "never refresh": more keyframe intervals than the sequence has is the same thing.
    settings["refresh"] = refresh if refresh >= 2 else args.frames + 2
    if refresh == 1:
        fail("--refresh must be 0 (never) or >= 2 (it counts both keyframe ends of a segment)")

    prepare_official_imports(torch, args.official)
    try:
        model = build_official_model(cfg)
    except ImportError as e:
        fail(f"importing the official code from {args.official} failed: {e}")
    load_official_weights(torch, model, tensors)
    model = model.float().eval()
    if args.poses_only:  # the official forward skips a head that is None
        model.longstream.point_head = None
        model.longstream.depth_head = None

    frames = synthetic_frames(np, args.frames, args.height, args.width)
    images = torch.from_numpy(frames)[None]
    print(f"official: {args.mode}, {args.frames} frames {args.height}x{args.width}, stride {settings['keyframe_stride']}, "
          f"refresh {refresh}, window {settings['window']}, PyTorch {torch.__version__} on {torch.get_num_threads()} "
          f"CPU threads ...", flush=True)
    with torch.no_grad():
        official, is_keyframe, keyframe_indices, frame_ms, total_s = run_official(torch, model, images, settings)
    official_fps = args.frames / total_s

    with tempfile.TemporaryDirectory(prefix="compare_official_") as workdir:
        engine = run_engine_bench(args, settings, workdir)
        check = None
        if not args.no_check:
            with torch.no_grad():
                check = check_agreement(np, torch, args, settings, frames, official, is_keyframe, keyframe_indices,
                                        workdir)

    run = engine["runs"][0]
    engine_fps = float(run["fps"])
    official_device = f"PyTorch {torch.__version__} CPU, {torch.get_num_threads()} threads"
    engine_device = f"{engine.get('device', '?')} ({engine.get('device_type', '?')})"
    print()
    print(f"{args.mode}, {args.frames} frames at {args.height}x{args.width}, weights {os.path.basename(args.weights)} "
          f"({engine['weights']['dtype']} on the engine)")
    official_steady, engine_steady = steady_fps(frame_ms), steady_fps(engine["frame_ms"])
    print(f"{'':10} {'FPS':>9} {'FPS 1..':>9} {'p50 ms':>9} {'first ms':>9}  device")
    print(f"{'official':10} {official_fps:9.3f} {official_steady:9.3f} {percentile(frame_ms, 50):9.2f} "
          f"{frame_ms[0]:9.2f}  {official_device}")
    print(f"{'engine':10} {engine_fps:9.3f} {engine_steady:9.3f} {run['latency_ms']['p50']:9.2f} "
          f"{engine['frame_ms'][0]:9.2f}  {engine_device}")
    ratio = engine_fps / official_fps if official_fps > 0 else float("inf")
    steady_ratio = engine_steady / official_steady
    print(f"ratio engine/official: {ratio:.2f}x over all frames, {steady_ratio:.2f}x without frame 0 "
          f"(FPS 1..; frame 0 carries one-off start-up costs)")
    if check is not None:
        print(f"check: official outputs finite: {check['official_outputs_finite']}; `longstream verify` of the engine "
              f"against this official run: {'PASS' if check['verify_exit_code'] == 0 else 'FAIL'}")
        for row in check["rows"]:
            print("  " + row)
        if check["verify_exit_code"] != 0 and not check["rows"]:
            print(check["log"])
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"mode": args.mode, "frames": args.frames, "size": [args.height, args.width],
                       "settings": {k: settings[k] for k in ("keyframe_stride", "window")} | {"refresh": refresh},
                       "official": {"fps": official_fps, "fps_without_frame0": official_steady,
                                    "latency_ms": {"p50": percentile(frame_ms, 50), "max": max(frame_ms)},
                                    "frame_ms": frame_ms, "device": official_device},
                       "engine": {"fps": engine_fps, "fps_without_frame0": engine_steady,
                                  "latency_ms": run["latency_ms"], "frame_ms": engine["frame_ms"],
                                  "device": engine_device},
                       "ratio_engine_over_official": ratio, "ratio_without_frame0": steady_ratio,
                       "check": None if check is None else {k: check[k] for k in ("official_outputs_finite",
                                                                                    "verify_exit_code", "rows")}},
                      f, indent=2)
    if check is not None and not check["passed"]:
        fail("the engine's outputs do not match the official ones (see the check above)")


if __name__ == "__main__":
    main()
