#!/usr/bin/env python3
"""A second, independent statement of the reference PV-RNN (docs/numerics.md sec. 2-5) in float64
numpy, sharing no code with models/: forward pass, BPTT, TF1 Adam, training and GLean planning.
It answers whether a gap between glean's numbers and the reference's comes from glean's code.

  pvrnn_statement.py train --template MODEL --data NPY --seed S --out MODEL [--epochs N]
      trains the template's architecture from scratch as the reference does (glorot-normal
      kernels, full batch, error dropout 0.5, lr 0.001, eps lr/10) and writes a glean model file;
      resumable from OUT.checkpoint.npz.
  pvrnn_statement.py plan --model MODEL --test CSV [CSV ...] [--runs R]
      plans every test sequence R times (A = 0, Adam at the model's plan rate, eps rate/10, the
      lowest-loss candidate) and prints RMSE and GD per test and their means.
  pvrnn_statement.py golden --data NPY
      the golden numbers of docs/numerics.md sec. 9 (deterministic weights, A and noise).
Needs python3-numpy and python3-protobuf; reads models through protoc --python_out."""

import argparse
import atexit
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def model_pb2():
    out = tempfile.mkdtemp(prefix="pvrnn_statement_")
    atexit.register(shutil.rmtree, out, ignore_errors=True)
    subprocess.run(["protoc", "-I" + os.path.join(ROOT, "proto"), "--python_out=" + out,
                    "glean/v1/model.proto"], check=True)
    sys.path.insert(0, out)
    from glean.v1 import model_pb2 as pb
    return pb


def llog(v):
    return np.log(np.clip(v, 1e-4, 1e4))


def in_clip(v):
    return ((v >= 1e-4) & (v <= 1e4)).astype(np.float64)


class Network:
    """The architecture of a glean model file's `architecture` message."""

    def __init__(self, arch):
        self.N = [l.neurons for l in arch.layers]
        self.Z = [l.z_units for l in arch.layers]
        self.tau = [float(l.tau) for l in arch.layers]
        self.w = [l.meta_prior for l in arch.layers]
        self.w_init, self.T, self.L = arch.w_init, arch.timesteps, len(arch.layers)
        self.dims = [(d.min, d.max, d.sigma, d.bins) for d in arch.dims]
        self.bins = self.dims[0][3]
        if any(d[3] != self.bins for d in self.dims):
            sys.exit(f"dims have {[d[3] for d in self.dims]} bins; the statement needs equal bins")
        self.C = sum(d[3] for d in self.dims)
        self.shapes = []
        for l in range(self.L):
            s, n, z = str(l + 1), self.N[l], self.Z[l]
            self.shapes += [("Wz" + s, (z, n)), ("bz" + s, (n,)), ("Wcl" + s, (n, n)),
                            ("bcl" + s, (n,))]
            if l < self.L - 1:
                self.shapes += [("Whl" + s, (self.N[l + 1], n)), ("bhl" + s, (n,))]
            self.shapes += [("Wh" + s, (n, n)), ("bh" + s, (n,)), ("Wpm" + s, (n, z)),
                            ("bpm" + s, (z,)), ("Wps" + s, (n, z)), ("bps" + s, (z,))]
        self.shapes += [("Wout", (self.N[0], self.C)), ("bout", (self.C,))]

    def glorot(self, rng):
        """TF's glorot_normal: a normal truncated at 2 s_raw; zero biases."""
        P = {}
        for name, shape in self.shapes:
            if name[0] != "W":
                P[name] = np.zeros(shape)
                continue
            v = rng.standard_normal(shape)
            while (bad := np.abs(v) > 2).any():
                v[bad] = rng.standard_normal(bad.sum())
            P[name] = v * np.sqrt(2.0 / (shape[0] + shape[1])) / 0.87962566103423978
        return P

    def encode(self, raw):
        """[T, D] raw -> [T, C], the reference's Gaussian softmax (sigma divides d^2)."""
        out = []
        for j, (lo, hi, sigma, q) in enumerate(self.dims):
            r = np.linspace(lo, hi, q)
            e = np.exp(-(r[None, :] - raw[:, j:j + 1]) ** 2 / sigma)
            out.append(e / e.sum(1, keepdims=True))
        return np.concatenate(out, 1)

    def decode(self, enc):
        """[T, C] -> [T, D], the expectation (the reference's unsoftmax)."""
        cols, o = [], 0
        for lo, hi, _, q in self.dims:
            cols.append(enc[:, o:o + q] @ np.linspace(lo, hi, q))
            o += q
        return np.stack(cols, 1)

    def run(self, P, A, eps, target, fw, grad=True):
        """One pass over B rows. A[l]: [T, B, 2 Z_l] (sigma pre-activations first); eps[l]:
        [T, B, Z_l]; target [T, B, C]; fw [T, B], the weight of each frame's error (0: unscored).
        Returns (per-row loss, outputs [T, B, C], (weight grads, A grads) or None)."""
        T, L, N, Z = self.T, self.L, self.N, self.Z
        B = target.shape[1]
        d = [np.zeros((B, n)) for n in N]
        h = [np.zeros((B, n)) for n in N]
        tape, X = [], np.zeros((T, B, self.C))
        row_loss = np.zeros(B)
        for k in range(T):
            steps, nd, nh = [], [None] * L, [None] * L
            for l in range(L):
                s = str(l + 1)
                if k == 0:
                    mp, sp, om = np.zeros((B, Z[l])), np.ones((B, Z[l])), self.w_init
                else:
                    mp = np.tanh(d[l] @ P["Wpm" + s] + P["bpm" + s])
                    sp = np.exp(d[l] @ P["Wps" + s] + P["bps" + s])
                    om = self.w[l]
                sq, mq = np.exp(A[l][k][:, :Z[l]]), np.tanh(A[l][k][:, Z[l]:])
                z = mq + sq * eps[l][k]
                pre = z @ P["Wz" + s] + P["bz" + s] + d[l] @ P["Wcl" + s] + P["bcl" + s]
                if l < L - 1:
                    pre = pre + d[l + 1] @ P["Whl" + s] + P["bhl" + s]
                u = pre @ P["Wh" + s] + P["bh" + s]
                nh[l] = (1 - 1 / self.tau[l]) * h[l] + u / self.tau[l]
                nd[l] = np.tanh(nh[l])
                vq, vp = sq ** 2, sp ** 2
                kappa = (1 + llog(vq) - llog(vp) - ((mq - mp) ** 2 + vq) / vp).sum(1) / Z[l]
                row_loss -= om * kappa
                steps.append(dict(mp=mp, sp=sp, sq=sq, mq=mq, z=z, eps=eps[l][k], pre=pre, om=om,
                                  below=d[l], above=d[l + 1] if l < L - 1 else None))
            d, h = nd, nh
            logits = (d[0] @ P["Wout"] + P["bout"]).reshape(B, -1, self.bins)
            x = np.exp(logits - logits.max(2, keepdims=True))
            x = (x / x.sum(2, keepdims=True)).reshape(B, self.C)
            X[k] = x
            t = target[k]
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = np.where(t > 0, t / x, 1.0)
            row_loss += fw[k] * (t * np.log(np.clip(ratio, 1e-4, 1e4))).sum(1)
            tape.append(dict(layers=steps, d=d, x=x, t=t, live=in_clip(ratio) * (t > 0)))
        if not grad:
            return row_loss, X, None
        G = {name: np.zeros(shape) for name, shape in self.shapes}
        GA = [np.zeros_like(a) for a in A]
        dd_next = [np.zeros((B, n)) for n in N]  # dLoss / d d_l^k through step k+1
        dh_next = [np.zeros((B, n)) for n in N]  # dLoss / d h_l^k through step k+1
        for k in range(T - 1, -1, -1):
            st = tape[k]
            tw = (st["t"] * st["live"]).reshape(B, -1, self.bins)
            dlogit = (st["x"].reshape(tw.shape) * tw.sum(2, keepdims=True) - tw).reshape(B, self.C)
            dlogit *= fw[k][:, None]
            G["Wout"] += st["d"][0].T @ dlogit
            G["bout"] += dlogit.sum(0)
            dd = [v.copy() for v in dd_next]
            dd[0] += dlogit @ P["Wout"].T
            dd_prev = [np.zeros((B, n)) for n in N]
            for l in range(L):
                s, c = str(l + 1), st["layers"][l]
                dh = dd[l] * (1 - st["d"][l] ** 2) + dh_next[l] * (1 - 1 / self.tau[l])
                dh_next[l] = dh
                du = dh / self.tau[l]
                G["Wh" + s] += c["pre"].T @ du
                G["bh" + s] += du.sum(0)
                dpre = du @ P["Wh" + s].T
                G["Wz" + s] += c["z"].T @ dpre
                G["bz" + s] += dpre.sum(0)
                G["Wcl" + s] += c["below"].T @ dpre
                G["bcl" + s] += dpre.sum(0)
                dd_prev[l] += dpre @ P["Wcl" + s].T
                if l < L - 1:
                    G["Whl" + s] += c["above"].T @ dpre
                    G["bhl" + s] += dpre.sum(0)
                    dd_prev[l + 1] += dpre @ P["Whl" + s].T
                dz = dpre @ P["Wz" + s].T
                f, diff = c["om"] / Z[l], c["mq"] - c["mp"]
                vq, vp = c["sq"] ** 2, c["sp"] ** 2
                GA[l][k][:, Z[l]:] += (dz + 2 * f * diff / vp) * (1 - c["mq"] ** 2)
                GA[l][k][:, :Z[l]] += dz * c["sq"] * c["eps"] - f * (2 * in_clip(vq) - 2 * vq / vp)
                if k > 0:
                    dpm = -2 * f * diff / vp * (1 - c["mp"] ** 2)
                    dps = -f * (2 * (diff ** 2 + vq) / vp - 2 * in_clip(vp))
                    G["Wpm" + s] += c["below"].T @ dpm
                    G["bpm" + s] += dpm.sum(0)
                    G["Wps" + s] += c["below"].T @ dps
                    G["bps" + s] += dps.sum(0)
                    dd_prev[l] += dpm @ P["Wpm" + s].T + dps @ P["Wps" + s].T
            dd_next = dd_prev
        return row_loss, X, (G, GA)


class Adam:
    """TF1's AdamOptimizer: lr_t = lr sqrt(1 - b2^t) / (1 - b1^t), eps not bias-corrected."""

    def __init__(self, lr, eps, state=None):
        self.lr, self.eps = lr, eps
        self.t, self.m, self.v = 0, {}, {}
        if state is not None:
            self.t = int(state["adam_t"])
            self.m = {k[7:]: state[k] for k in state.files if k.startswith("adam_m_")}
            self.v = {k[7:]: state[k] for k in state.files if k.startswith("adam_v_")}

    def step(self, params, grads):
        self.t += 1
        lr_t = self.lr * np.sqrt(1 - 0.999 ** self.t) / (1 - 0.9 ** self.t)
        for key, g in grads.items():
            m = self.m.setdefault(key, np.zeros_like(g))
            v = self.v.setdefault(key, np.zeros_like(g))
            m *= 0.9
            m += 0.1 * g
            v *= 0.999
            v += 0.001 * g * g
            params[key] -= lr_t * m / (np.sqrt(v) + self.eps)

    def state(self):
        out = {"adam_t": np.array(self.t)}
        out.update({"adam_m_" + k: v for k, v in self.m.items()})
        out.update({"adam_v_" + k: v for k, v in self.v.items()})
        return out


def read_model(pb, path):
    model = pb.Model()
    with open(path, "rb") as f:
        model.ParseFromString(f.read())
    if model.kind != "glean":
        sys.exit(f"{path}: kind = {model.kind!r}; the statement covers PV-RNN (glean) models only")
    return model


def tensor_dict(tensors):
    return {t.name: np.array(t.values, dtype=np.float64).reshape(tuple(t.shape)) for t in tensors}


def save_atomic_npz(path, arrays):
    tmp = path + ".tmp.npz"
    np.savez(tmp, **arrays)
    os.replace(tmp, path)


def train(args):
    pb = model_pb2()
    template = read_model(pb, args.template)
    net = Network(template.architecture)
    data = np.load(args.data).astype(np.float32).astype(np.float64)  # as TF feeds it
    S, T = data.shape[0], data.shape[1]
    if T != net.T or data.shape[2] != net.C:
        sys.exit(f"{args.data}: shape {data.shape}; the template needs [S, {net.T}, {net.C}]")
    for field in ("epochs", "checkpoint_interval"):
        if getattr(args, field) < 1:
            sys.exit(f"--{field} = {getattr(args, field)}; need >= 1")
    if not args.learning_rate > 0:
        sys.exit(f"--learning_rate = {args.learning_rate}; need > 0")
    target = np.transpose(data, (1, 0, 2))
    lr = args.learning_rate
    checkpoint = args.out + ".checkpoint.npz"
    rng = np.random.default_rng(args.seed)
    if os.path.exists(checkpoint):
        state = np.load(checkpoint, allow_pickle=False)
        for field in ("seed", "learning_rate"):
            if float(state[field]) != float(getattr(args, field)):
                sys.exit(f"{checkpoint}: trained with --{field} = {state[field]}, not "
                         f"{getattr(args, field)}; resume with the same, or another --out")
        params = {k[2:]: state[k].copy() for k in state.files if k.startswith("p_")}
        adam = Adam(lr, lr / 10, state)
        rng.bit_generator.state = json.loads(str(state["rng"]))
        epoch = int(state["epoch"])
        print(f"resumed at epoch {epoch}", flush=True)
    else:
        params = net.glorot(rng)
        for l in range(net.L):
            params["A%d" % (l + 1)] = np.zeros((T, S, 2 * net.Z[l]))
        adam, epoch = Adam(lr, lr / 10), 0
    P = {name: params[name] for name, _ in net.shapes}
    A = [params["A%d" % (l + 1)] for l in range(net.L)]
    start, first = time.time(), epoch
    while epoch < args.epochs:
        eps = [rng.standard_normal((T, S, z)) for z in net.Z]
        kept = rng.integers(0, 2, size=(T, S)).astype(np.float64)  # error dropout, p = 0.5
        rows, _, (G, GA) = net.run(P, A, eps, target, kept * 2.0 / net.C)
        grads = dict(G)
        grads.update({"A%d" % (l + 1): GA[l] for l in range(net.L)})
        adam.step(params, grads)
        epoch += 1
        if epoch % args.checkpoint_interval == 0 or epoch == args.epochs:
            arrays = {"p_" + k: v for k, v in params.items()}
            arrays.update(adam.state())
            arrays["epoch"] = np.array(epoch)
            arrays["seed"], arrays["learning_rate"] = np.array(args.seed), np.array(lr)
            arrays["rng"] = np.array(json.dumps(rng.bit_generator.state))
            save_atomic_npz(checkpoint, arrays)
            rate = (epoch - first) / (time.time() - start)
            print(f"epoch {epoch}/{args.epochs}  {rate:.0f} epoch/s  loss/T {rows.sum() / T:.5f}  "
                  f"ETA {(args.epochs - epoch) / rate:.0f}s", flush=True)
    model = pb.Model()
    model.CopyFrom(template)
    model.name = args.name or os.path.splitext(os.path.basename(args.out))[0]
    del model.weights[:]
    del model.adaptation[:]
    for name, shape in net.shapes:
        model.weights.add(name=name, shape=list(shape), values=params[name].ravel().tolist())
    for l in range(net.L):
        a = params["A%d" % (l + 1)]
        model.adaptation.add(name="A%d" % (l + 1), shape=list(a.shape), values=a.ravel().tolist())
    model.provenance.Clear()
    model.provenance.epochs = epoch
    model.provenance.seed = args.seed
    model.provenance.dataset_path = args.data
    model.provenance.sequences = S
    model.provenance.glean_version = "scripts/pvrnn_statement.py"
    tmp = args.out + ".tmp"
    with open(tmp, "wb") as f:
        f.write(model.SerializeToString())
    os.replace(tmp, args.out)
    print(f"wrote {args.out}", flush=True)


def plan(args):
    pb = model_pb2()
    model = read_model(pb, args.model)
    net = Network(model.architecture)
    P = tensor_dict(model.weights)
    T, K = net.T, args.candidates or model.plan_defaults.candidates
    rate, iterations = model.plan_defaults.rate, args.iterations or model.plan_defaults.iterations
    D = len(net.dims)
    goal_dims = list(model.architecture.goal_dims) or list(range(D))
    goal_mask = np.zeros(net.C)
    for j in goal_dims:
        goal_mask[j * net.bins:(j + 1) * net.bins] = 1
    weight = (T / 3 + (1 if len(goal_dims) < D else 0)) / net.C
    rmses, gds = [], []
    for path in args.test:
        truth = np.loadtxt(path, delimiter=",", skiprows=1)[:, 1:]
        enc = net.encode(truth).astype(np.float32).astype(np.float64)
        target = np.zeros((T, K, net.C))
        target[0], target[T - 1] = enc[0], enc[T - 1] * goal_mask
        fw = np.zeros((T, K))
        fw[0] = fw[T - 1] = weight
        r_run, g_run = [], []
        for run in range(args.runs):
            rng = np.random.default_rng([args.seed, run])
            A = [np.zeros((T, K, 2 * z)) for z in net.Z]
            adam = Adam(rate, rate / 10)
            params = {"A%d" % l: A[l] for l in range(net.L)}
            # The last pass scores and decodes the optimised A with fresh noise, as glean does.
            for it in range(iterations + 1):
                eps = [rng.standard_normal((T, K, z)) for z in net.Z]
                rows, X, grads = net.run(P, A, eps, target, fw, grad=it < iterations)
                if grads is not None:
                    adam.step(params, {"A%d" % l: grads[1][l] for l in range(net.L)})
            best = int(np.argmin(rows))
            plan_raw = net.decode(X[:, best, :])
            r_run.append(np.sqrt(np.mean((plan_raw - truth) ** 2)))
            g_run.append(np.sum((plan_raw[-1, goal_dims] - truth[-1, goal_dims]) ** 2))
        rmses.append(np.mean(r_run))
        gds.append(np.mean(g_run))
        print(f"{os.path.basename(path)}  RMSE {rmses[-1]:.4f}  GD {gds[-1]:.2e}", flush=True)
    print(f"mean  RMSE {np.mean(rmses):.4f}  GD {np.mean(gds):.2e}")


def golden(args):
    """The golden set-up (docs/numerics.md sec. 9): weights 0.5 sin(0.7k + p), biases 0.1 cos(0.3k + p), A 0.3
    sin(0.13k + 0.5), noise sin(0.37t + 1.1n + 2.3l + 0.7j + 0.2), train sequences 0-2."""
    pb = model_pb2()
    arch = pb.Architecture()
    for n, z, tau, w in [(20, 2, 4, 0.01), (10, 1, 8, 0.005)]:
        arch.layers.add(neurons=n, z_units=z, tau=tau, meta_prior=w)
    arch.w_init, arch.timesteps = 0.01, 30
    for name in "xy":
        arch.dims.add(name=name, min=0, max=1, sigma=0.005, bins=10)
    net = Network(arch)
    P = {}
    for p, (name, shape) in enumerate(net.shapes, start=1):
        k = np.arange(int(np.prod(shape)), dtype=np.float64)
        v = 0.5 * np.sin(0.7 * k + p) if name[0] == "W" else 0.1 * np.cos(0.3 * k + p)
        P[name] = v.reshape(shape)
    T, S = 30, 3
    flat = 0.3 * np.sin(0.13 * np.arange(T * 3 * S * 4) + 0.5)
    full = flat.reshape(T, 3, S, 4)
    A = [full[:, 1, :, :4].copy(), full[:, 2, :, :2].copy()]
    t, n = np.meshgrid(np.arange(T), np.arange(S), indexing="ij")
    eps = [np.stack([np.sin(0.37 * t + 1.1 * n + 2.3 * (l + 1) + 0.7 * j + 0.2)
                     for j in range(net.Z[l])], 2) for l in range(2)]
    data = np.load(args.data).astype(np.float32).astype(np.float64)
    target = np.transpose(data[:S], (1, 0, 2))
    rows, X, (G, GA) = net.run(P, A, eps, target, np.full((T, S), 1.0 / net.C))
    print("test-form total: %.9g" % rows.sum())
    print("x[seq0][t=0][:3]: %.9g %.9g %.9g" % tuple(X[0, 0, :3]))
    print("dA[0,1,0,0]: %.9g" % GA[0][0, 0, 0])
    print("dA[5,1,1,2]: %.9g" % GA[0][5, 1, 2])
    print("dA[29,2,2,1]: %.9g" % GA[1][29, 2, 1])
    print("dWout[3,7]: %.9g" % G["Wout"][3, 7])
    print("dbh1[4]: %.9g" % G["bh1"][4])


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    t = sub.add_parser("train")
    t.add_argument("--template", required=True, help="a glean model file with the architecture")
    t.add_argument("--data", required=True, help="the softmax-encoded training npy")
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--epochs", type=int, default=50000)
    t.add_argument("--learning_rate", type=float, default=0.001)
    t.add_argument("--checkpoint_interval", type=int, default=2000)
    t.add_argument("--name", default="")
    t.add_argument("--out", required=True)
    p = sub.add_parser("plan")
    p.add_argument("--model", required=True)
    p.add_argument("--test", nargs="+", required=True)
    p.add_argument("--runs", type=int, default=10)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--iterations", type=int, default=0)
    p.add_argument("--candidates", type=int, default=0)
    g = sub.add_parser("golden")
    g.add_argument("--data", required=True)
    args = parser.parse_args()
    {"train": train, "plan": plan, "golden": golden}[args.command](args)


if __name__ == "__main__":
    main()
