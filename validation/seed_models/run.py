"""Seed models: our topology matches the seed paper's element counts, element lengths and sizes.

Claim (seed sec. 2.2, Table 4): the asymmetric model (bus + one panel) has 29 elements of
0.35 m and measures about 0.35 x 1.4 x 0.70 m; the symmetric model (bus + two panels) has
32 elements of 0.31 m and measures about 0.35 x 1.6 x 0.62 m; the origin is the centre of
mass (sec. 3.2). Additionally each free model has exactly six rigid-body modes.

Writes into ``out``: ``asymmetric.png``, ``symmetric.png`` (renders with node numbers),
``node_tables.md`` (node coordinates and element connectivity), ``summary.txt`` (mass,
inertia, lowest free-free frequencies); the full mode adds ``modes_<name>.png`` (first
three elastic mode shapes). Raises AssertionError if a claim fails.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from spinevo.structure import SEED_MODEL_NAMES, modal_analysis, seed_model  # noqa: E402
from spinevo.structure.modal import count_rigid_body_modes  # noqa: E402

SEED_SPEC = {  # seed sec. 2.2 and Table 4: elements, element length [m], approximate extent [m]
    "asymmetric": (29, 0.35, (0.35, 1.4, 0.70)),
    "symmetric": (32, 0.31, (0.35, 1.6, 0.62)),
}
EXTENT_RTOL = 0.13  # "about": with 0.31 m elements X cannot be 0.35 m (11.4 % short), the largest gap


def check_model(model) -> dict:
    """Check one model against the seed's figures; return a summary dict. Raises AssertionError."""
    n_el, L, size = SEED_SPEC[model.name]
    f = model.frame
    assert f.n_elements == n_el, f"{model.name}: {f.n_elements} elements, seed has {n_el}"
    lengths = f.element_lengths()
    assert np.allclose(lengths, L, rtol=1e-12), f"{model.name}: element lengths {lengths.min()}..{lengths.max()} != {L} m"
    ext = model.extent()
    assert np.allclose(ext, size, rtol=EXTENT_RTOL), f"{model.name}: extent {ext} m vs seed about {size} m"
    com = f.center_of_mass()
    assert np.allclose(com, 0.0, atol=1e-14), f"{model.name}: CoM {com} is not the origin"
    K, M = f.assemble()
    res = modal_analysis(K, M)
    n_rigid = count_rigid_body_modes(res)
    assert n_rigid == 6, f"{model.name}: {n_rigid} zero-frequency modes, expected 6"
    clamped = modal_analysis(K, M, f.node_dofs(model.bus_nodes), n_modes=6)
    return dict(extent=ext, mass=f.mass(), inertia=f.inertia(), freqs=res.frequency_hz[6:12], res=res,
                clamped=clamped.frequency_hz)


def node_table_markdown(model) -> str:
    """Markdown tables of node coordinates (CoM frame) and element connectivity."""
    f = model.frame
    role = {}
    for i in model.bus_nodes:
        role[i] = "bus"
    for p, nodes in enumerate(model.panel_nodes):
        for i in nodes:
            role[i] = f"panel {p}"
    for p, edge in enumerate(model.root_edges):
        for i in edge:
            role[i] = f"bus, root edge of panel {p}" + (" (root node)" if i == model.root_nodes[p] else "")
    lines = [f"### {model.name}: nodes (m, centre of mass at the origin)", "",
             "| node | label | x | y | z | role |", "|---:|---|---:|---:|---:|---|"]
    for i, xyz in enumerate(f.nodes):
        x, y, z = np.round(xyz, 10) + 0.0  # no "-0.0000" from roundoff of the CoM shift
        extra = "; seed 'Node 1'" if i == model.node1 else ""
        lines.append(f"| {i} | {f.names[i]} | {x:+.4f} | {y:+.4f} | {z:+.4f} | {role[i]}{extra} |")
    lines += ["", f"### {model.name}: elements (all {model.element_length} m)", "",
              "| element | node 1 | node 2 | part | direction |", "|---:|---:|---:|---|---|"]
    part = {e: "bus" for e in model.bus_elements}
    for p, els in enumerate(model.panel_elements):
        for e in els:
            part[e] = f"panel {p}"
    for e, (i, j) in enumerate(f.elements):
        d = f.nodes[j] - f.nodes[i]
        a = int(np.argmax(np.abs(d)))
        lines.append(f"| {e} | {i} | {j} | {part[e]} | {'+' if d[a] > 0 else '-'}{'XYZ'[a]} |")
    return "\n".join(lines) + "\n"


def _draw(ax, model, displacement=None, scale=0.0, annotate=True):
    f = model.frame
    x = f.nodes if displacement is None else f.nodes + scale * displacement
    bus = set(model.bus_elements)
    for e, (i, j) in enumerate(f.elements):
        colour = "0.25" if e in bus else "tab:blue"
        if displacement is not None:
            ax.plot(*f.nodes[[i, j]].T, color="0.8", lw=0.8)
        ax.plot(*x[[i, j]].T, color=colour, lw=2.0 if e in bus else 1.5)
    if annotate:
        for i, p in enumerate(f.nodes):
            ax.text(*p, f" {i}", fontsize=7, color="tab:red" if i == model.node1 else "k")
        ax.scatter(0, 0, 0, marker="+", color="tab:red", s=60)
    ext = np.ptp(f.nodes, axis=0)
    ax.set_box_aspect(ext / ext.max())
    for axis, nbins in ((ax.xaxis, 2), (ax.yaxis, 4), (ax.zaxis, 3)):
        axis.set_major_locator(MaxNLocator(nbins))
    ax.tick_params(labelsize=7)
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Y [m]")
    ax.set_zlabel("Z [m]")


def render(model, path: Path) -> None:
    """Render the model with node numbers (bus grey, panels blue, + = centre of mass)."""
    fig = plt.figure(figsize=(6.0, 4.5))
    ax = fig.add_subplot(projection="3d")
    _draw(ax, model)
    ax.view_init(elev=22, azim=-58)
    ax.set_title(f"seed {model.name} model: {model.frame.n_elements} elements of {model.element_length} m", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def render_modes(model, res, path: Path, n: int = 3) -> None:
    """First n elastic free-free mode shapes (node displacements, scaled)."""
    fig = plt.figure(figsize=(4.0 * n, 3.8))
    ext = np.ptp(model.frame.nodes, axis=0).max()
    for k in range(n):
        phi = res.modes[:, 6 + k]
        u = np.c_[phi[0::6], phi[1::6], phi[2::6]]
        ax = fig.add_subplot(1, n, k + 1, projection="3d")
        _draw(ax, model, u, 0.15 * ext / np.abs(u).max(), annotate=False)
        ax.view_init(elev=22, azim=-58)
        ax.set_title(f"mode {7 + k}: {res.frequency_hz[6 + k]:.3f} Hz", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=70)
    plt.close(fig)


def main(fast: bool = False, out: Path | None = None) -> None:
    out = Path(__file__).resolve().parent / "output" if out is None else Path(out)
    out.mkdir(parents=True, exist_ok=True)
    tables, summary = [], []
    for name in SEED_MODEL_NAMES:
        model = seed_model(name)
        s = check_model(model)
        render(model, out / f"{name}.png")
        if not fast:
            render_modes(model, s["res"], out / f"modes_{name}.png")
        tables.append(node_table_markdown(model))
        I = s["inertia"]
        summary.append(
            f"{name}: {model.frame.n_elements} elements x {model.element_length} m, {model.frame.n_nodes} nodes, "
            f"extent {np.round(s['extent'], 4).tolist()} m (seed about {list(SEED_SPEC[name][2])} m), "
            f"mass {s['mass']:.5f} kg\n  inertia about CoM [kg m^2]: diag {np.round(np.diag(I), 6).tolist()}, "
            f"max |off-diag| {np.abs(I - np.diag(np.diag(I))).max():.3e}\n"
            f"  lowest free-free elastic frequencies [Hz]: {np.round(s['freqs'], 4).tolist()}\n"
            f"  lowest frequencies with all bus nodes clamped [Hz]: {np.round(s['clamped'], 4).tolist()}\n"
            f"  {model.description}"
        )
        print(summary[-1])
    (out / "node_tables.md").write_text("\n".join(tables))
    (out / "summary.txt").write_text("\n".join(summary) + "\n")
    print(f"seed_models: claims hold; wrote {out}")


if __name__ == "__main__":
    main()
