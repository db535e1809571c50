"""The training step of `travlab bench step`, in PyTorch on the CPU.

The same network (RandLA-Net as travlab builds it: widths 16 and 64, two
random down-samplings by 4, local spatial encoding of relative xyz and
distance, attentive pooling, decoder with nearest up-sampling, 32-d unit
embeddings), the regression head, a bank of 2 x 128 proxies with the
SoftTriple class similarity and loss, the regression loss, backward and
Adam, on two patches of 45,056 points normalised as one batch (a query
and a support patch, as `Trainer::step` runs them) at 2 threads. Prints
the median of 5 steps after one warm-up step. The patches' neighbourhoods
are built once, outside the timing (travlab's step builds its own).

    python3 -m venv /tmp/torch && /tmp/torch/bin/pip install torch
    /tmp/torch/bin/python app/bench/pytorch_step.py
"""

import argparse
import statistics
import time

import torch
import torch.nn as nn
import torch.nn.functional as F

K = 16


def knn(points, queries, k):
    """Indices (len(queries), k) of the k nearest points, by brute force."""
    out = []
    for chunk in torch.split(queries, 2048):
        d = torch.cdist(chunk, points)
        out.append(d.topk(k, dim=1, largest=False).indices)
    return torch.cat(out)


def pyramid(points, ratios, generator):
    """Each layer a random prefix of a shuffle, as travlab's `Pyramid`."""
    order = torch.randperm(len(points), generator=generator)
    current = points[order]
    layers = []
    neighbours = knn(current, current, K)
    for ratio in ratios:
        nxt = current[: len(current) // ratio]
        layers.append(
            {
                "xyz": current,
                "neighbours": neighbours,
                "pool": neighbours[: len(nxt)],
                "up": knn(nxt, current, 1)[:, 0],
            }
        )
        current = nxt
        neighbours = knn(current, current, K)
    return layers


def stack(a, b):
    """Two pyramids as one batch: b's rows after a's in every layer."""
    out = []
    for i, (la, lb) in enumerate(zip(a, b)):
        rows = len(la["xyz"])
        nxt = len(a[i + 1]["xyz"]) if i + 1 < len(a) else len(la["pool"])
        out.append(
            {
                "xyz": torch.cat([la["xyz"], lb["xyz"]]),
                "neighbours": torch.cat([la["neighbours"], lb["neighbours"] + rows]),
                "pool": torch.cat([la["pool"], lb["pool"] + rows]),
                "up": torch.cat([la["up"], lb["up"] + nxt]),
            }
        )
    return out


class SharedMlp(nn.Module):
    def __init__(self, c_in, c_out, norm=True, slope=0.2):
        super().__init__()
        self.linear = nn.Linear(c_in, c_out)
        self.norm = nn.BatchNorm1d(c_out) if norm else None
        self.slope = slope

    def forward(self, x):
        shape = x.shape
        y = self.linear(x.reshape(-1, shape[-1]))
        if self.norm is not None:
            y = self.norm(y)
        if self.slope is not None:
            y = F.leaky_relu(y, self.slope)
        return y.reshape(*shape[:-1], y.shape[-1])


def geometry(xyz, neighbours):
    rel = xyz[:, None, :] - xyz[neighbours]
    return torch.cat([rel.norm(dim=-1, keepdim=True), rel], dim=-1)


class AttentivePooling(nn.Module):
    def __init__(self, c, c_out):
        super().__init__()
        self.score = nn.Linear(c, c, bias=False)
        self.mlp = SharedMlp(c, c_out)

    def forward(self, f, g, neighbours):
        feat = torch.cat([f[neighbours], g], dim=-1)
        weights = torch.softmax(self.score(feat), dim=1)
        return self.mlp((weights * feat).sum(dim=1))


class Block(nn.Module):
    def __init__(self, c_in, d_out):
        super().__init__()
        half = d_out // 2
        self.input = SharedMlp(c_in, half)
        self.encode1 = SharedMlp(4, half)
        self.pool1 = AttentivePooling(2 * half, half)
        self.encode2 = SharedMlp(half, half)
        self.pool2 = AttentivePooling(2 * half, d_out)
        self.output = SharedMlp(d_out, 2 * d_out, slope=None)
        self.shortcut = SharedMlp(c_in, 2 * d_out, slope=None)

    def forward(self, x, xyz, neighbours):
        f = self.input(x)
        g = self.encode1(geometry(xyz, neighbours))
        f = self.pool1(f, g, neighbours)
        g = self.encode2(g)
        f = self.pool2(f, g, neighbours)
        return F.leaky_relu(self.output(f) + self.shortcut(x), 0.2)


class RandLaNet(nn.Module):
    def __init__(self, widths=(16, 64), embedding=32):
        super().__init__()
        self.input = SharedMlp(3, 8)
        blocks, skips, c = [], [], 8
        for i, d in enumerate(widths):
            blocks.append(Block(c, d))
            c = 2 * d
            skips += [c, c] if i == 0 else [c]
        self.blocks = nn.ModuleList(blocks)
        self.middle = SharedMlp(c, c)
        decoder = []
        for j in range(len(widths)):
            skip = skips[len(skips) - j - 2]
            decoder.append(SharedMlp(skip + c, skip))
            c = skip
        self.decoder = nn.ModuleList(decoder)
        self.fc1 = SharedMlp(c, 64)
        self.fc2 = SharedMlp(64, 32)
        self.embed = SharedMlp(32, embedding, norm=False, slope=None)

    def forward(self, x, layers):
        f = self.input(x)
        skips = []
        for i, (block, layer) in enumerate(zip(self.blocks, layers)):
            encoded = block(f, layer["xyz"], layer["neighbours"])
            sampled = encoded[layer["pool"]].max(dim=1).values
            if i == 0:
                skips.append(encoded)
            skips.append(sampled)
            f = sampled
        f = self.middle(f)
        for j, mlp in enumerate(self.decoder):
            up = f[layers[len(layers) - j - 1]["up"]]
            f = mlp(torch.cat([skips[len(skips) - j - 2], up], dim=-1))
        return F.normalize(self.embed(self.fc2(self.fc1(f))), dim=-1)


def class_similarity(logits, temperature):
    return (torch.softmax(logits / temperature, dim=-1) * logits).sum(dim=-1)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--points", type=int, default=45_056)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--patches", type=int, choices=(1, 2), default=2)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    gen = torch.Generator().manual_seed(1)
    # A patch of terrain: a disc of points on a gently rolling surface.
    r = torch.rand(args.points, generator=gen).sqrt() * 12.0
    a = torch.rand(args.points, generator=gen) * 6.2832
    x, y = r * a.cos(), r * a.sin()
    z = 0.3 * (0.4 * x).sin() * (0.3 * y).cos() + 0.02 * torch.randn(args.points, generator=gen)
    points = torch.stack([x, y, z], dim=1)
    layers = pyramid(points, (4, 4), gen)
    if args.patches == 2:
        layers = stack(layers, pyramid(points.flip(0), (4, 4), gen))
    labels = (layers[0]["xyz"][:, 2] < 0.0).float()

    net = RandLaNet()
    head = nn.Sequential(nn.Linear(32, 32), nn.LeakyReLU(0.2), nn.Linear(32, 1))
    proxies = nn.Parameter(torch.randn(256, 32, generator=gen))
    params = list(net.parameters()) + list(head.parameters()) + [proxies]
    adam = torch.optim.Adam(params, lr=1e-4)
    net.train()

    def step():
        emb = net(layers[0]["xyz"], layers)
        logits = emb @ F.normalize(proxies, dim=-1).t()
        s_pos = class_similarity(logits[:, :128], 0.05)
        s_neg = class_similarity(logits[:, 128:], 0.05)
        sign = labels * 2.0 - 1.0
        seg = F.softplus(20.0 * (0.01 - sign * (s_pos - s_neg))).mean()
        reg = (torch.sigmoid(head(emb)[:, 0]) - 0.5).pow(2).mean()
        loss = seg + reg
        adam.zero_grad()
        loss.backward()
        adam.step()
        return loss.item()

    step()
    times = []
    for _ in range(args.repeat):
        start = time.perf_counter()
        step()
        times.append(time.perf_counter() - start)
    print(
        f"pytorch {torch.__version__}, {args.threads} threads, {args.patches} patch(es) of {args.points}: "
        f"training step median {statistics.median(times):.3f} s "
        f"(min {min(times):.3f}, max {max(times):.3f})"
    )


if __name__ == "__main__":
    main()
