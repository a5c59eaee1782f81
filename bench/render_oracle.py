#!/usr/bin/env python3
"""Where pass 2's hierarchy error comes from (docs/rendering.md, "Session 4"): copies of
kernels/integrate.cl in which a node used whole is evaluated by an oracle that reads its members
(so slower than brute force: a diagnostic, never a renderer), each run by `lucent bench render
--sweep-only` through LUCENT_KERNEL_DIR, so the error against brute force of every variant is
measured on the same vertices.

    python3 bench/render_oracle.py --lucent build/lucent --mesh ../shared/assets/dragon.glb \\
        --model chessboard-ours.exr --out /tmp/oracle [--sweep 1] [--epsilons 0.05,0.1]

Variants (a node's members j, area a_j, source strength S_j; R_j their exact R^_d to the query):
  base       the renderer as it is (the node at its irradiance-weighted position, mean materials)
  exact      sum_j R_j S_j                                  (a check: the brute force's value)
  light      mean_a(R_j) x node S: every member exact, the light taken as even over the node
  query      the query side's profile averaged exactly over the members, the source side as base
  source     the source side averaged exactly over the members, the query side as base
  radial     base x the exact light-weighted mean of the radial part sqrt(G_s G_q)(r_j) / its value
  straddle   exact for nodes that straddle the window's edge (some members in, some out), base else
  cover      base with the fraction of the node inside the window (a box of the node's spread at
             each side's offset) and the offset moved to that part's centre: a cheap rule
The script edits the kernel's text at fixed anchors: it fails loudly if the kernel has changed."""
import argparse
import json
import os
import shutil
import subprocess
import sys

WHOLE = "    if (whole) {  // used whole\n#if MODE != 1"
NPIX = "#define NPIX (W * H)"
NODE_RD = "// R^_d of a node used whole (position np"

RADIAL = """// The radial part of R^_d at r pixels (oracle): sqrt(G_s G_q) (ours), g_s g_q (SubEdit).
static float4 radial_g(__global const float4* gs, __global const float4* gq, __global const float* knots, float r) {
  int s = 0;
  float u = 1.0f;
  if (r >= knots[S - 1]) s = S - 2;
  else {
    for (int k = 1; k < S - 1; ++k) s += r >= knots[k];
    u = (r - knots[s]) / (knots[s + 1] - knots[s]);
  }
  const float4 a = (1.0f - u) * gs[s] + u * gs[s + 1], b = (1.0f - u) * gq[s] + u * gq[s + 1];
#if KIND == 1
  return fabs(a * b);
#else
  return sqrt(fmax(a, (float4)(0.0f)) * fmax(b, (float4)(0.0f)));
#endif
}

"""

# The oracle block: member sums first, then the variant's node value.
ORACLE = """    if (whole) {  // used whole
#if MODE == 0
      {
        const int j0 = info.y, j1 = info.x < n_nodes ? node_info[info.x].y : n;
        float4 pq = (float4)(0.0f), ps = (float4)(0.0f), gm = (float4)(0.0f);
        float3 ex = (float3)(0.0f), ew = (float3)(0.0f);
        float asum = 0.0f, lsum = 0.0f;
        int nin = 0, nout = 0;
        __global const float4* nmp = node_mat + nd * (1 + NODE_VALUES);
#if AVG
        const bool avg = nmp[0].x != 0.0f;
#else
        const bool avg = false;  // node_mat is a dummy buffer
#endif
        __global const float4* gs = avg ? nmp + 1 : iso + vmat[rep] * S;
        for (int j = j0; j < j1; ++j) {
          const float4 pj = vpos[j];
          const float3 dj = po - pj.xyz;
          const float2 a = plane_offset(vt[j].xyz, vb[j].xyz, dj, inv_pitch), b = plane_offset(to, bo, -dj, inv_pitch);
          asum += pj.w;
          pq += pj.w * profile(mo, b, MATERIAL_PASS);
          ps += pj.w * profile(vmat[j], a, MATERIAL_PASS);
          const float3 wj = pair_rd(vmat[j], a, mo, b, MATERIAL_PASS);
          ew += pj.w * wj;
          ex += wj * vsrc[j].xyz;
          const float l = dot(vsrc[j].xyz, (float3)(0.2126f, 0.7152f, 0.0722f));
          gm += l * radial_g(gs, iso + mo * S, knots, length(dj) * inv_pitch);
          lsum += l;
          const bool in = fabs(a.x) <= WINDOW_HALF && fabs(a.y) <= WINDOW_HALF && fabs(b.x) <= WINDOW_HALF &&
                          fabs(b.y) <= WINDOW_HALF;
          nin += in;
          nout += !in;
        }
        pq /= asum, ps /= asum, ew /= asum;
        const float2 dsn = plane_offset(vt[rep].xyz, vb[rep].xyz, dn, inv_pitch), dqn = plane_offset(to, bo, -dn, inv_pitch);
#if AVG
        const float4 psn = avg ? node_source(nmp + 1, vmat[rep], dsn, MATERIAL_PASS) : profile(vmat[rep], dsn, MATERIAL_PASS);
#else
        const float4 psn = profile(vmat[rep], dsn, MATERIAL_PASS);
#endif
        const float4 pqn = profile(mo, dqn, MATERIAL_PASS);
        const float3 base = node_rd(rep, np, node_pos[3 * nd + 1], node_pos[3 * nd + 2], po, to, bo, mo, inv_pitch, vt,
                                    vb, vmat, node_mat + nd * (1 + NODE_VALUES), MATERIAL_PASS);
        const float3 sn = vsrc[n + nd].xyz;
#if ORACLE == 1
        acc += ex;
#elif ORACLE == 2
        acc += ew * sn;
#elif ORACLE == 3
        acc += sqrt(fmax(psn, 0.0f) * fmax(pq, 0.0f)).xyz * sn;
#elif ORACLE == 4
        acc += sqrt(fmax(ps, 0.0f) * fmax(pqn, 0.0f)).xyz * sn;
#elif ORACLE == 5
        {
          const float4 g0 = radial_g(gs, iso + mo * S, knots, length(dn) * inv_pitch);
          const float4 k = lsum > 0.0f ? select((float4)(1.0f), gm / lsum / g0, g0 > (float4)(0.0f)) : (float4)(1.0f);
          acc += base * k.xyz * sn;
        }
#elif ORACLE == 6
        acc += (nin > 0 && nout > 0) ? ex : base * sn;
#endif
        count += 1;
        nd = info.x;
        continue;
      }
#endif
#if MODE != 1"""

COVER_OLD = """#else
  const float3 dd = po - np;
  return NODE_PAIR(plane_offset(ts, bs, dd, inv_pitch), plane_offset(to, bo, -dd, inv_pitch));
#endif"""
COVER_NEW = """#else
  const float3 dd = po - np;
  float2 ds = plane_offset(ts, bs, dd, inv_pitch), dq = plane_offset(to, bo, -dd, inv_pitch);
  const float a = sqrt(1.5f * fmax(c0.x + c0.y + c0.z, 0.0f)) * inv_pitch;  // box half-width, pixels
  float cs = 1.0f, cq = 1.0f;
  if (a > 0.0f)
    for (int k = 0; k < 2; ++k) {
      const float d1 = k ? ds.y : ds.x, d2 = k ? dq.y : dq.x;
      const float lo1 = fmax(d1 - a, -WINDOW_HALF), hi1 = fmin(d1 + a, WINDOW_HALF);
      const float lo2 = fmax(d2 - a, -WINDOW_HALF), hi2 = fmin(d2 + a, WINDOW_HALF);
      cs *= clamp((hi1 - lo1) / (2.0f * a), 0.0f, 1.0f);
      cq *= clamp((hi2 - lo2) / (2.0f * a), 0.0f, 1.0f);
      if (hi1 > lo1) { if (k) ds.y = 0.5f * (lo1 + hi1); else ds.x = 0.5f * (lo1 + hi1); }
      if (hi2 > lo2) { if (k) dq.y = 0.5f * (lo2 + hi2); else dq.x = 0.5f * (lo2 + hi2); }
    }
  const float cover = fmin(cs, cq);
  if (cover <= 0.0f) return (float3)(0.0f);
  return cover * NODE_PAIR(ds, dq);
#endif"""

VARIANTS = {"base": None, "exact": 1, "light": 2, "query": 3, "source": 4, "radial": 5, "straddle": 6, "cover": "cover"}


def patched(src, variant):
    for anchor in (WHOLE, NPIX, NODE_RD, COVER_OLD):
        if src.count(anchor) != 1:
            sys.exit(f"render_oracle: kernels/integrate.cl changed (anchor not found once): {anchor[:40]!r}")
    k = VARIANTS[variant]
    if k is None:
        return src
    if k == "cover":
        return src.replace(COVER_OLD, COVER_NEW)
    src = src.replace(NPIX, f"#define ORACLE {k}\n{NPIX}").replace(NODE_RD, RADIAL + NODE_RD)
    return src.replace(WHOLE, ORACLE)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--lucent", default="build/lucent")
    ap.add_argument("--kernels", default="kernels", help="the kernel folder to copy")
    ap.add_argument("--mesh", required=True)
    ap.add_argument("--model", required=True)
    ap.add_argument("--out", required=True, help="work folder (kernel copies, JSON)")
    ap.add_argument("--sweep", default="1")
    ap.add_argument("--epsilons", default="0.05,0.1")
    ap.add_argument("--brute-stride", default="64")
    ap.add_argument("--variants", default=",".join(VARIANTS))
    ap.add_argument("--power", action="store_true", help="the power criterion (default: --area-cut, area / dist^2)")
    a = ap.parse_args()
    src = open(os.path.join(a.kernels, "integrate.cl")).read()
    rows = []
    for v in a.variants.split(","):
        if v not in VARIANTS:
            sys.exit(f"render_oracle: unknown variant {v!r} (known: {', '.join(VARIANTS)})")
        kd = os.path.join(a.out, "kernels-" + v)
        shutil.rmtree(kd, ignore_errors=True)
        shutil.copytree(a.kernels, kd)
        with open(os.path.join(kd, "integrate.cl"), "w") as f:
            f.write(patched(src, v))
        cmd = [a.lucent, "bench", "render", "--mesh", a.mesh, "--model", a.model, "--sweep-only", "--sweep", a.sweep,
               "--sweep-epsilons", a.epsilons, "--brute-stride", a.brute_stride, "--no-peak", "--json"]
        if not a.power:
            cmd.append("--area-cut")
        r = subprocess.run(cmd, env=dict(os.environ, LUCENT_KERNEL_DIR=kd), capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"render_oracle: {v}: lucent failed:\n{r.stderr[-2000:]}")
        with open(os.path.join(a.out, v + ".json"), "w") as f:
            f.write(r.stdout)
        for s in json.loads(r.stdout)["support_sweep"]:
            rows.append((v, s["support_vertices"], s["epsilon"], 100 * s["rms"], s["cpu_speedup"]))
            print(f"{v:9s} support {s['support_vertices']:7.0f}  eps {s['epsilon']:.3f}  RMS {100 * s['rms']:.3f}%  "
                  f"CPU speedup {s['cpu_speedup']:.2f}", flush=True)
    print("\n| variant | support | epsilon | RMS vs brute force | CPU speedup |\n| --- | ---: | ---: | ---: | ---: |")
    for v, sv, e, rms, sp in rows:
        print(f"| {v} | {sv:,.0f} | {e:g} | {rms:.3f}% | {sp:.2f} |")


if __name__ == "__main__":
    main()
