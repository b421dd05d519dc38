#!/usr/bin/python3
"""Time the official LongStream PyTorch implementation and this engine side by side.

Both run the same weight file, the same synthetic frames (the pattern of
longstream-bench), the same keyframe schedule and the same protocol settings; the
script prints both FPS figures and their ratio, and (unless --no-check) checks that
the engine reproduces the official outputs of this very run with `longstream verify`.

The official code is imported at run time from a checkout the user gives
(--official, github.com/3DAgentWorld/LongStream); nothing of it is part of this
project. It runs on PyTorch 2.x on CUDA (--torch-device cuda, the default where CUDA is
available) and on Debian's python3-torch 1.13 on the CPU (run with /usr/bin/python3).

Several input sizes, modes and precisions can be given as comma lists; the official model
is built and loaded once and every combination runs in turn. Precisions: fp32 (strict:
TF32 off for matmuls and cuDNN convolutions, as the released code computes), tf32 (TF32
matmuls and convolutions), bf16 (tf32 plus torch.autocast to bfloat16), default (PyTorch's
own flags untouched). The engine side is either run here (--bench) or read from
longstream-bench JSON files written before (--engine-results), e.g. by
benchmarks/device/check.sh.

Example:
  /usr/bin/python3 benchmarks/compare_official.py --official /tmp/longstream-official \\
      --weights ../shared/golden/tiny_weights.safetensors --input-size 56x70 --frames 20 \\
      --mode stream-causal --refresh 3 --keyframe-stride 4 --window 5 --threads 2 \\
      --bench build/benchmarks/longstream-bench
"""
import argparse
import contextlib
import glob
import json
import mmap
import os
import re
import struct
import subprocess
import sys
import tempfile
import time
import traceback
import types
from functools import partial


def fail(message):
    print("compare_official: error: " + message, file=sys.stderr)
    sys.exit(1)


MODES = ("stream-causal", "stream-window", "batch")
PRECISIONS = ("fp32", "tf32", "bf16", "default")


def comma_list(text, allowed, what):
    items = [x.strip() for x in text.split(",") if x.strip()]
    if not items:
        fail(f"{what}: empty list")
    for x in items:
        if allowed is not None and x not in allowed:
            fail(f"{what}: unknown value '{x}' (allowed: {', '.join(allowed)})")
    return items


def parse_args():
    p = argparse.ArgumentParser(description="Official PyTorch LongStream vs this engine: FPS on the same weights, "
                                            "inputs and settings, and an output agreement check.")
    p.add_argument("--official", required=True, help="checkout of github.com/3DAgentWorld/LongStream")
    p.add_argument("--weights", required=True, help="W.safetensors with official key names and a `config` metadata entry")
    p.add_argument("--frames", type=int, default=20)
    p.add_argument("--input-size", dest="size", default="56x70",
                   help="model input HxW, multiples of the patch size; a comma list runs each")
    p.add_argument("--size", dest="old_size", default=None, help=argparse.SUPPRESS)
    p.add_argument("--mode", default="stream-causal", help="stream-causal, stream-window or batch; a comma list runs each")
    p.add_argument("--precision", default="fp32",
                   help="official side: fp32 (strict), tf32, bf16 (autocast) or default (PyTorch's flags); a comma list")
    p.add_argument("--torch-device", default=None, choices=["cuda", "cpu"],
                   help="where the official code runs (default: cuda if available, else cpu)")
    p.add_argument("--refresh", type=int, default=None, help="keyframes per segment, 0 = never (default: the config's)")
    p.add_argument("--keyframe-stride", type=int, default=None, help="default: the config's")
    p.add_argument("--window", type=int, default=None, help="stream-window cache window in frames (default: the config's)")
    p.add_argument("--threads", type=int, default=os.cpu_count(), help="CPU threads for PyTorch (and lavapipe)")
    p.add_argument("--time-limit", type=float, default=0,
                   help="seconds per official run: stop before the next frame (from the fourth on) once exceeded; "
                        "such a run reports the frames it did and is not checked (0: no limit)")
    engine = p.add_mutually_exclusive_group()
    engine.add_argument("--bench", default=None, help="the engine's longstream-bench binary, run for each size and mode")
    engine.add_argument("--engine-results", nargs="+", default=None, metavar="BENCH.json",
                        help="longstream-bench --json files (with their --csv next to them, same name) to compare "
                             "with instead of running the bench; matched by input size, mode and dtypes")
    p.add_argument("--cli", default=None, help="the engine's longstream binary for the check "
                                               "(default: ../cli/longstream next to --bench's folder)")
    p.add_argument("--engine-args", default="", help="extra longstream-bench options, e.g. \"--device 0\"")
    p.add_argument("--poses-only", action="store_true", help="skip the depth and point heads in both")
    p.add_argument("--no-check", action="store_true", help="skip the output agreement check (same as --check none)")
    p.add_argument("--check", default="all", choices=["all", "first", "none"],
                   help="which fp32 runs `longstream verify` checks: all, those of the first input size, none")
    p.add_argument("--json", default=None, help="also write the figures as JSON")
    a = p.parse_args()
    if a.old_size is not None:  # renamed as in longstream-bench, where --size would read as run's long side
        fail("--size is now --input-size HxW (the model input size)")
    a.sizes = []
    for text in comma_list(a.size, None, "--input-size"):
        m = re.fullmatch(r"(\d+)x(\d+)", text)
        if not m:
            fail("--input-size must be HxW, e.g. 56x70")
        a.sizes.append((int(m.group(1)), int(m.group(2))))
    a.modes = comma_list(a.mode, MODES, "--mode")
    a.precisions = comma_list(a.precision, PRECISIONS, "--precision")
    if a.no_check:
        a.check = "none"
    if a.frames < 1:
        fail("--frames must be >= 1")
    if a.time_limit < 0:
        fail("--time-limit must be >= 0")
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


def torch_version(torch):
    m = re.match(r"(\d+)\.(\d+)", torch.__version__)
    return (int(m.group(1)), int(m.group(2))) if m else (0, 0)


def choose_torch_device(torch, requested):
    cuda = torch.cuda.is_available()
    if requested == "cuda" and not cuda:
        fail(f"--torch-device cuda: PyTorch {torch.__version__} sees no CUDA device "
             f"(built with CUDA: {torch.version.cuda or 'no'})")
    return torch.device(requested or ("cuda" if cuda else "cpu"))


def synchronize(torch, device):
    if device.type == "cuda":
        torch.cuda.synchronize(device)


@contextlib.contextmanager
def precision_mode(torch, device, precision):
    """fp32: TF32 off everywhere (PyTorch's own default keeps it on for cuDNN convolutions);
    tf32: TF32 matmuls and convolutions; bf16: tf32 and autocast to bfloat16; default: as is."""
    if device.type != "cuda" and precision == "tf32":
        raise ValueError("tf32 exists on CUDA devices only")
    saved = (torch.backends.cuda.matmul.allow_tf32, torch.backends.cudnn.allow_tf32)
    try:
        if precision == "fp32":
            torch.backends.cuda.matmul.allow_tf32 = False
            torch.backends.cudnn.allow_tf32 = False
        elif precision in ("tf32", "bf16"):
            torch.backends.cuda.matmul.allow_tf32 = True
            torch.backends.cudnn.allow_tf32 = True
        if precision == "bf16":
            with torch.autocast(device_type=device.type, dtype=torch.bfloat16):
                yield
        else:
            yield
    finally:
        torch.backends.cuda.matmul.allow_tf32, torch.backends.cudnn.allow_tf32 = saved


# --- safetensors (reader and the small writer the check needs) ------------------------------

_NUMPY_DTYPES = {"F32": "<f4", "F64": "<f8", "F16": "<f2", "I32": "<i4", "I64": "<i8", "U8": "u1"}


def read_safetensors(np, path):
    """Arrays viewing the file through a read-only map (the released model is 4.4 GiB)."""
    try:
        with open(path, "rb") as f:
            (header_len,) = struct.unpack("<Q", f.read(8))
            header = json.loads(f.read(header_len))
            data = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)
    except (OSError, struct.error, ValueError) as e:
        fail(f"{path}: cannot read a safetensors file ({e})")
    metadata = header.pop("__metadata__", {}) or {}
    tensors = {}
    base = 8 + header_len
    for name, info in header.items():
        if info["dtype"] not in _NUMPY_DTYPES:
            fail(f"{path}: tensor {name} has unsupported dtype {info['dtype']}")
        begin, end = info["data_offsets"]
        dtype = np.dtype(_NUMPY_DTYPES[info["dtype"]])
        array = np.frombuffer(data, dtype=dtype, count=(end - begin) // dtype.itemsize, offset=base + begin)
        tensors[name] = array.reshape(info["shape"])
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


def build_official_model(cfg, torch=None, device=None):
    """On PyTorch 2.x with a CUDA device the modules are created on it (their random
    initialisation, overwritten by the weights, is then fast); otherwise on the CPU."""
    if torch is not None and device is not None and device.type == "cuda" and torch_version(torch) >= (2, 0):
        with device:
            return build_official_model(cfg)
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
        state[name] = torch.from_numpy(array.astype("<f4", copy=True))  # a writable copy of the mapped file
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


class OutOfTime(Exception):
    """Raised inside the official procedure once --time-limit is spent."""


def run_official(torch, device, model, images, settings, time_limit_s=0):
    """Runs the official procedure once; returns its outputs (None when the time limit
    stopped it), the keyframe schedule, the wall time of each frame (for batch windows: the
    window's time shared by its new frames) and the total wall time. The official code moves
    each frame to the model's device itself; CUDA work is synchronised around every timing."""
    from longstream.streaming import refresh as refresh_module
    from longstream.streaming.keyframe_selector import KeyframeSelector
    from longstream.streaming.stream_session import StreamSession

    S = images.shape[1]
    stride = settings["keyframe_stride"]
    is_keyframe, keyframe_indices = KeyframeSelector(min_interval=stride, max_interval=stride, force_first=True,
                                                     mode="fixed").select_keyframes(S, 1)
    rel_pose_cfg = {"num_iterations": settings["iterations"]}
    frame_ms = []
    out = None
    synchronize(torch, device)
    t0 = time.perf_counter()
    out_of_time = lambda: time_limit_s > 0 and time.perf_counter() - t0 > time_limit_s  # noqa: E731

    if settings["mode"] == "batch":
        window_ms = []
        started = {}

        def before(module, args):
            synchronize(torch, device)
            started["t"] = time.perf_counter()

        def after(module, args, output):
            synchronize(torch, device)
            window_ms.append(1e3 * (time.perf_counter() - started["t"]))
            if out_of_time() and len(window_ms) * (settings["refresh"] - 1) * stride < S - 1:
                raise OutOfTime()

        pre = model.register_forward_pre_hook(before)
        post = model.register_forward_hook(after)
        try:
            out = refresh_module.run_batch_refresh(model, images, is_keyframe, keyframe_indices, "causal",
                                                   keyframe_stride=stride, refresh=settings["refresh"],
                                                   rel_pose_cfg=rel_pose_cfg)
        except OutOfTime:
            out = None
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
                if record and len(frame_ms) >= 3 and out_of_time():
                    raise OutOfTime()  # before a new frame: every counted frame is complete
                synchronize(torch, device)
                t = time.perf_counter()
                result = super().forward_stream(images, is_keyframe, keyframe_indices, record)
                synchronize(torch, device)
                ms = 1e3 * (time.perf_counter() - t)
                if record:
                    frame_ms.append(ms)
                else:  # the refresh keyframe's second pass belongs to that frame
                    frame_ms[-1] += ms
                return result

        mode = "causal" if settings["mode"] == "stream-causal" else "window"
        refresh_module.StreamSession = TimedSession
        try:
            out = refresh_module.run_streaming_refresh(model, images, is_keyframe, keyframe_indices, mode,
                                                       window_size=settings["window"], refresh=settings["refresh"],
                                                       rel_pose_cfg=rel_pose_cfg)
        except OutOfTime:
            out = None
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


def dtype_label(bench):
    w, kv = bench.get("weights", {}).get("dtype", "?"), bench.get("kv_dtype", "?")
    return w if w == kv else f"weights {w}, K/V {kv}"


def summarise_engine(bench, run, csv_path):
    """The figures of one run of a longstream-bench --json file (and its per-frame CSV, if any)."""
    frame_ms = []
    if csv_path and os.path.isfile(csv_path):
        with open(csv_path) as f:  # frame,latency_ms,...
            rows = [line.split(",") for line in f.read().splitlines()[1:] if line]
        frame_ms = [float(r[1]) for r in sorted(rows, key=lambda r: int(r[0]))]
    return {"fps": float(run["fps"]), "fps_without_frame0": steady_fps(frame_ms) if frame_ms else float("nan"),
            "latency_ms": run["latency_ms"], "frame_ms": frame_ms, "frames": run.get("frames"),
            "time_limited": bool(run.get("time_limited", False)), "settings": run.get("settings", {}),
            "dtype": dtype_label(bench), "device": f"{bench.get('device', '?')} ({bench.get('device_type', '?')})"}


def bench_runs(bench, path):
    """(height, width, mode, run, csv path) of every run in a longstream-bench --json file."""
    for i, run in enumerate(bench["runs"]):
        size = run.get("size", bench["size"])  # older files: one size, at the top
        csv = run.get("csv")
        if csv and not os.path.isabs(csv) and not os.path.isfile(csv):
            csv = os.path.join(os.path.dirname(path), os.path.basename(csv))
        if not csv and path.endswith(".json"):
            csv = path[:-5] + (f"_{i}.csv" if len(bench["runs"]) > 1 else ".csv")
        yield int(size["height"]), int(size["width"]), run["mode"], run, csv


def run_engine_bench(args, settings, height, width, mode, workdir):
    out_json = os.path.join(workdir, f"engine_{height}x{width}_{mode}.json")
    out_csv = out_json[:-5] + ".csv"
    cmd = [args.bench, "--model", args.weights, "--input-size", f"{height}x{width}", "--frames", str(args.frames),
           "--mode", mode, "--window", str(settings["window"]), "--refresh", str(settings["engine_refresh"]),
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
        bench = json.load(f)
    run = bench["runs"][0]
    figures = summarise_engine(bench, run, out_csv)
    return {figures["dtype"]: figures}


def load_engine_results(paths):
    """{(height, width, mode): {dtype label: figures}} from longstream-bench JSON files."""
    found = {}
    for pattern in paths:
        for path in sorted(glob.glob(pattern)) or [pattern]:
            try:
                with open(path) as f:
                    bench = json.load(f)
                runs = list(bench_runs(bench, path))
            except (OSError, ValueError, KeyError, IndexError, TypeError) as e:
                print(f"note: {path}: not a longstream-bench result ({e}); ignored", file=sys.stderr)
                continue
            for height, width, mode, run, csv in runs:
                figures = summarise_engine(bench, run, csv)
                figures["file"] = path
                found.setdefault((height, width, mode), {})[figures["dtype"]] = figures
    return found


PROCEDURE_NAMES = {"stream-causal": "stream_causal", "stream-window": "stream_window", "batch": "batch_refresh"}


def check_agreement(np, torch, args, settings, mode, images, official, is_keyframe, keyframe_indices, workdir):
    """Writes the inputs and the official outputs as a golden-format IO file and lets
    `longstream verify` rerun the same procedure on the engine and compare every output."""
    from longstream.utils.camera import compose_abs_from_rel

    cli = args.cli or (os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(args.bench))), "cli", "longstream")
                       if args.bench else "")
    if not cli or not os.path.isfile(cli):
        return {"official_outputs_finite": None, "verify_exit_code": None, "passed": False, "rows": [],
                "log": f"the check needs the engine's longstream binary ({cli or 'none given'}); pass --cli or --no-check"}
    proc = PROCEDURE_NAMES[mode]
    as_f32 = lambda t: t.detach().to(torch.float32).cpu().numpy()  # noqa: E731
    tensors = {"images": images, "is_keyframe": is_keyframe[0].to(torch.int32).numpy(),
               "keyframe_indices": keyframe_indices[0].to(torch.int32).numpy()}
    rel = official["rel_pose_enc"][0].detach().cpu()
    tensors[proc + "/rel_pose_enc"] = as_f32(rel)
    tensors[proc + "/abs_pose_enc"] = as_f32(compose_abs_from_rel(rel, keyframe_indices[0].cpu()))
    tensors[proc + "/predicted_scale_factor"] = as_f32(official["predicted_scale_factor"]).reshape(1)
    if not args.poses_only:
        tensors[proc + "/depth"] = as_f32(official["depth"][0, ..., 0])
        tensors[proc + "/depth_conf"] = as_f32(official["depth_conf"][0])
        tensors[proc + "/world_points"] = as_f32(official["world_points"][0])
        tensors[proc + "/world_points_conf"] = as_f32(official["world_points_conf"][0])
    finite = all(np.isfinite(t).all() for k, t in tensors.items() if "/" in k)
    call = (f"{proc}: mode={mode} keyframe_stride={settings['keyframe_stride']} "
            f"refresh={settings['refresh']} window_size={settings['window']}")
    io_path = os.path.join(workdir, "official_io.safetensors")
    write_safetensors(np, io_path, tensors, {"procedures": json.dumps({proc: call}),
                                             "generator": "benchmarks/compare_official.py"})
    cmd = [cli, "verify", "--weights", args.weights, "--io", io_path] + [
        x for x in args.engine_args.split() if x]  # e.g. --device 0
    result = subprocess.run(cmd, env=engine_environment(args.threads), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    os.remove(io_path)
    rows = [line for line in result.stdout.splitlines() if line.startswith(proc + "/")]
    return {"official_outputs_finite": bool(finite), "verify_exit_code": result.returncode,
            "passed": result.returncode == 0 and finite, "rows": rows, "log": result.stdout}


# --- main ------------------------------------------------------------------------------------

def ratio(a, b):
    return a / b if b and b > 0 and a == a and b == b else float("nan")


def official_device_name(torch, device, precision):
    if device.type == "cuda":
        return f"PyTorch {torch.__version__} {torch.cuda.get_device_name(device)} (CUDA {torch.version.cuda}), {precision}"
    return f"PyTorch {torch.__version__} CPU, {torch.get_num_threads()} threads, {precision}"


def print_run(r):
    o, size = r["official"], r["size"]
    print()
    print(f"{r['mode']}, {r['frames']} frames at {size[0]}x{size[1]}, official {r['precision']}"
          + (" (stopped by --time-limit)" if r["time_limited"] else ""))
    print(f"{'':14} {'FPS':>9} {'FPS 1..':>9} {'p50 ms':>9} {'first ms':>9}  device")
    if "error" in o:
        print(f"{'official':14} failed: {o['error']}")
    else:
        print(f"{'official':14} {o['fps']:9.3f} {o['fps_without_frame0']:9.3f} {o['latency_ms']['p50']:9.2f} "
              f"{o['frame_ms'][0]:9.2f}  {o['device']}")
    for label, e in r["engine"].items():
        first = f"{e['frame_ms'][0]:9.2f}" if e["frame_ms"] else f"{'-':>9}"
        print(f"{'engine ' + label:14} {e['fps']:9.3f} {e['fps_without_frame0']:9.3f} {e['latency_ms']['p50']:9.2f} "
              f"{first}  {e['device']}")
        if "error" not in o:
            print(f"  ratio engine {label} / official {r['precision']}: {r['ratios'][label]['fps']:.2f}x over all frames, "
                  f"{r['ratios'][label]['fps_without_frame0']:.2f}x without frame 0")
    c = r.get("check")
    if c is not None:
        print(f"check: official outputs finite: {c['official_outputs_finite']}; `longstream verify` of the engine "
              f"against this official run: {'PASS' if c['passed'] else 'FAIL'}")
        for row in c["rows"]:
            print("  " + row)
        if not c["passed"] and not c["rows"]:
            print(c["log"])


def write_json(args, torch, device, load_s, runs):
    if not args.json:
        return
    with open(args.json + ".tmp", "w") as f:
        json.dump({"torch": {"version": torch.__version__, "device": str(device),
                             "device_name": torch.cuda.get_device_name(device) if device.type == "cuda" else "CPU",
                             "cuda": torch.version.cuda, "threads": torch.get_num_threads()},
                   "weights": args.weights, "official_load_s": load_s, "frames": args.frames,
                   "runs": [dict(r, check=None if r["check"] is None else
                                 {k: r["check"][k] for k in ("official_outputs_finite", "verify_exit_code", "passed",
                                                              "rows")}) for r in runs]},
                  f, indent=2)
    os.replace(args.json + ".tmp", args.json)


def main():
    args = parse_args()
    check_official_checkout(args.official)
    np, torch = import_numeric_libraries(args.threads)
    device = choose_torch_device(torch, args.torch_device)
    if args.bench and not os.path.isfile(args.bench):
        fail(f"--bench {args.bench}: no such file (build the longstream-bench target)")
    if device.type != "cuda" and "tf32" in args.precisions:
        if args.precisions == ["tf32"]:
            fail("--precision tf32: TF32 exists on CUDA devices only (this run is on the CPU)")
        args.precisions = [p for p in args.precisions if p != "tf32"]
        print("note: --precision tf32 skipped: TF32 exists on CUDA devices only (this run is on the CPU)", file=sys.stderr)
    if device.type != "cuda" and torch_version(torch) < (2, 0) and "bf16" in args.precisions and len(args.precisions) > 1:
        # CPU autocast of PyTorch 1.x leaves layer_norm out of its float32 list, and the official
        # q/k norms then see bfloat16 inputs with float32 weights.
        args.precisions = [p for p in args.precisions if p != "bf16"]
        print(f"note: --precision bf16 skipped: CPU autocast of PyTorch {torch.__version__} cannot run the official "
              f"model (layer_norm is not autocast on the CPU before 2.0)", file=sys.stderr)

    tensors, metadata = read_safetensors(np, args.weights)
    cfg = dict(RELEASED)
    if "config" in metadata:
        cfg.update(json.loads(metadata["config"]))
    else:
        print("note: the weight file has no `config` metadata; assuming the released architecture", file=sys.stderr)
    for key in ("image_height", "image_width"):  # only the golden case's default size; any multiple of 14 works
        cfg.pop(key, None)
    patch = cfg["patch_size"]
    for height, width in args.sizes:
        if height % patch or width % patch:
            fail(f"--input-size {height}x{width}: height and width must be multiples of {patch}")

    settings = {"iterations": int(cfg.get("rel_pose_iterations", 4)),
                "keyframe_stride": args.keyframe_stride or int(cfg["keyframe_stride"]),
                "window": args.window or int(cfg["window_size"])}
    refresh = int(cfg["refresh"]) if args.refresh is None else args.refresh
    settings["engine_refresh"] = refresh
    # The official code has no "never refresh": more keyframe intervals than the sequence has is the same thing.
    settings["refresh"] = refresh if refresh >= 2 else args.frames + 2
    if refresh == 1:
        fail("--refresh must be 0 (never) or >= 2 (it counts both keyframe ends of a segment)")

    engine_results = load_engine_results(args.engine_results) if args.engine_results else {}
    prepare_official_imports(torch, args.official)
    t_load = time.perf_counter()
    try:
        model = build_official_model(cfg, torch, device)
    except ImportError as e:
        fail(f"importing the official code from {args.official} failed: {e}")
    load_official_weights(torch, model, tensors)
    del tensors
    model = model.float().to(device).eval()
    synchronize(torch, device)
    load_s = time.perf_counter() - t_load
    if args.poses_only:  # the official forward skips a head that is None
        model.longstream.point_head = None
        model.longstream.depth_head = None
    print(f"official: PyTorch {torch.__version__} on {device}"
          + (f" ({torch.cuda.get_device_name(device)}, CUDA {torch.version.cuda})" if device.type == "cuda" else
             f" ({torch.get_num_threads()} CPU threads)")
          + f"; model built and loaded in {load_s:.1f} s", flush=True)

    runs = []
    failed_checks = 0
    with tempfile.TemporaryDirectory(prefix="compare_official_") as workdir:
        for size_index, (height, width) in enumerate(args.sizes):
            frames = synthetic_frames(np, args.frames, height, width)
            images = torch.from_numpy(frames)[None]
            for mode in args.modes:
                engine = engine_results.get((height, width, mode), {})
                if args.bench:
                    engine = run_engine_bench(args, settings, height, width, mode, workdir)
                elif args.engine_results and not engine:
                    print(f"note: no engine result for {height}x{width} {mode} among --engine-results", file=sys.stderr)
                for precision in args.precisions:
                    run_settings = dict(settings, mode=mode)
                    print(f"official: {mode}, {args.frames} frames {height}x{width}, {precision}, stride "
                          f"{settings['keyframe_stride']}, refresh {refresh}, window {settings['window']} ...", flush=True)
                    r = {"size": [height, width], "mode": mode, "precision": precision, "frames_requested": args.frames,
                         "settings": {"keyframe_stride": settings["keyframe_stride"], "window": settings["window"],
                                      "refresh": refresh}}
                    official = None
                    try:
                        with torch.no_grad(), precision_mode(torch, device, precision):
                            official, is_keyframe, keyframe_indices, frame_ms, total_s = run_official(
                                torch, device, model, images, run_settings, args.time_limit)
                        r["frames"] = len(frame_ms)
                        r["time_limited"] = official is None
                        r["official"] = {"fps": len(frame_ms) / total_s, "fps_without_frame0": steady_fps(frame_ms),
                                         "latency_ms": {"p50": percentile(frame_ms, 50), "max": max(frame_ms)},
                                         "frame_ms": frame_ms, "device": official_device_name(torch, device, precision)}
                    except Exception as e:  # noqa: BLE001  (one failing configuration must not stop the others)
                        r["frames"], r["time_limited"] = 0, False
                        where = traceback.extract_tb(e.__traceback__)[-1]
                        r["official"] = {"error": f"{type(e).__name__}: {e} (at {where.filename}:{where.lineno})",
                                         "device": official_device_name(torch, device, precision)}
                    r["engine"] = engine
                    r["ratios"] = {label: {"fps": ratio(e["fps"], r["official"].get("fps")),
                                           "fps_without_frame0": ratio(e["fps_without_frame0"],
                                                                       r["official"].get("fps_without_frame0"))}
                                   for label, e in engine.items()}
                    checked = (precision == "fp32" and official is not None and
                               (args.check == "all" or (args.check == "first" and size_index == 0)))
                    r["check"] = None
                    if checked:
                        with torch.no_grad():
                            r["check"] = check_agreement(np, torch, args, run_settings, mode, frames, official,
                                                         is_keyframe, keyframe_indices, workdir)
                        failed_checks += not r["check"]["passed"]
                    del official
                    if device.type == "cuda":
                        torch.cuda.empty_cache()
                    print_run(r)
                    runs.append(r)
                    write_json(args, torch, device, load_s, runs)  # after every run: an interruption keeps them

    write_json(args, torch, device, load_s, runs)
    if any("error" in r["official"] for r in runs):
        fail("some official runs failed (see above)")
    if failed_checks:
        fail("the engine's outputs do not match the official ones (see the check above)")


if __name__ == "__main__":
    main()
