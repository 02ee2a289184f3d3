"""Synthetic top-Kinect table videos with ground truth, for the table detector and tracker.

A camera 0.9 m above a white table, pitched down; 2-4 coloured box toys on the table; a hand on
an arm reaching in from the image bottom (the child's side) that hovers over one toy (occlusion)
and grasps and lifts another off the table; a lighting change (global gain ramp); Gaussian
sensor noise on colour and depth, and depth holes. Everything is drawn from the scene geometry,
so the ground truth (ids, image centres, on-table, visibility, heights above the table) is exact.

The registered depth is rendered straight on the colour grid (what the foundation's
``register_depth`` delivers), CV_32F metres, NaN holes.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

__all__ = [
    "TableVideo", "evaluate", "make_video", "print_evaluation",
]


TOY_COLOURS_BGR = [(40, 40, 200), (40, 150, 40), (190, 70, 30), (150, 40, 130)]  # red green blue purple
SKIN_BGR = (95, 120, 170)
SLEEVE_BGR = (110, 60, 40)


@dataclass
class TableVideo:
    """Frames and their truth. ``truth[k]`` is a list of dicts: id, centre_px (u, v; the centroid
    of the toy's silhouette), top_px (its top face centre), on_table, visible (on the table and at
    least half of it uncovered), height_m (its top above the table)."""

    frames: list = field(default_factory=list)  # (H, W, 3) uint8 BGR
    depths: list = field(default_factory=list)  # (H, W) float32 metres, NaN holes
    truth: list = field(default_factory=list)
    K: np.ndarray = None
    picked_id: int = -1  # the toy that is lifted
    picked_frame: int = -1  # first frame it is off the table
    hovered_id: int = -1  # the toy the hand passes over


class _Scene:
    def __init__(self, width, height, rng):
        self.width, self.height = width, height
        f = 0.9 * width
        self.K = np.array([[f, 0, width / 2.0], [0, f, height / 2.0], [0, 0, 1.0]])
        pitch = np.deg2rad(rng.uniform(55, 70))
        self.up = np.array([0.0, -np.cos(pitch), -np.sin(pitch)])  # table normal, towards the camera
        self.camera_height = rng.uniform(0.85, 0.95)
        # table frame: origin where the optical axis meets the plane, e1 = camera x, e2 away
        z0 = self.camera_height / np.sin(pitch)
        self.origin = np.array([0.0, 0.0, z0])
        self.e1 = np.array([1.0, 0.0, 0.0])
        self.e2 = np.cross(self.up, self.e1)
        if self.e2 @ np.array([0, 0, 1.0]) < 0:
            self.e2 = -self.e2

    def point(self, s1, s2, h=0.0):
        return self.origin + s1 * self.e1 + s2 * self.e2 + h * self.up

    def project(self, X):
        X = np.atleast_2d(X)
        uv = (self.K @ X.T).T
        return uv[:, :2] / uv[:, 2:3]

    def rays(self):
        u, v = np.meshgrid(np.arange(self.width), np.arange(self.height))
        return np.stack([(u - self.K[0, 2]) / self.K[0, 0], (v - self.K[1, 2]) / self.K[1, 1], np.ones_like(u, float)],
                        axis=-1)

    def box_polygon(self, s1, s2, half, h):
        corners = []
        for a in (-half, half):
            for b in (-half, half):
                corners.append(self.point(s1 + a, s2 + b, 0.0))
                corners.append(self.point(s1 + a, s2 + b, h))
        pts = self.project(np.array(corners)).astype(np.float32)
        return cv2.convexHull(pts).reshape(-1, 2)


def _smoothstep(t):
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3 - 2 * t)


def make_video(seed=0, n_frames=120, width=320, height=240, n_toys=None, noise_sigma=4.0,
               depth_noise_m=0.003, hole_fraction=0.01, lighting_drop=0.25):
    """One synthetic video (see the module docstring); ``seed`` fixes everything."""
    rng = np.random.default_rng(seed)
    scene = _Scene(width, height, rng)
    n_toys = int(rng.integers(2, 5)) if n_toys is None else n_toys
    # toys spread along the table width, a little jitter in depth
    xs = np.linspace(-0.27, 0.27, n_toys) + rng.uniform(-0.03, 0.03, n_toys)
    ys = rng.uniform(-0.08, 0.08, n_toys)
    halves = rng.uniform(0.03, 0.045, n_toys)
    heights = rng.uniform(0.04, 0.08, n_toys)
    colours = [TOY_COLOURS_BGR[i % len(TOY_COLOURS_BGR)] for i in rng.permutation(len(TOY_COLOURS_BGR))[:n_toys]]
    order = rng.permutation(n_toys)
    picked, hovered = int(order[0]), int(order[1])
    table_corners = np.array([scene.point(a, b) for a, b in ((-0.42, -0.35), (0.42, -0.35), (0.42, 0.3), (-0.42, 0.3))])
    table_poly = scene.project(table_corners).astype(np.int32)
    # hand timeline (frames): hover over `hovered`, then grasp and lift `picked`
    t_hover = (0.15 * n_frames, 0.24 * n_frames, 0.30 * n_frames, 0.40 * n_frames)  # in, over, leave, out
    t_pick = (0.5 * n_frames, 0.62 * n_frames, 0.7 * n_frames, 0.85 * n_frames)  # in, grasp, lift, out
    rest = np.array([0.0, -0.5])  # hand rest position off the table, towards the child
    rays = scene.rays()
    denominator = rays @ scene.up  # up . r (< 0 on the table side)
    background = rng.normal(70, 12, (height, width, 3)).clip(0, 255)
    background = cv2.GaussianBlur(background, (0, 0), 3)
    video = TableVideo(K=scene.K, picked_id=picked, hovered_id=hovered)

    def hand_state(k):
        """Hand position on the table (s1, s2), its height, and whether it carries the picked toy."""
        def path(times, target, hover_h):
            a, b, c, d = times
            if k < a or k > d:
                return None
            if k < b:
                w = _smoothstep((k - a) / (b - a))
                return rest + w * (target - rest), hover_h, False
            if k < c:
                return target, hover_h, False
            w = _smoothstep((k - c) / (d - c))
            return target + w * (rest - target), hover_h + 0.25 * w, True
        hov = path(t_hover, np.array([xs[hovered], ys[hovered]]), 0.16)
        if hov is not None:
            return hov[0], hov[1], False
        pick = path(t_pick, np.array([xs[picked], ys[picked]]), heights[picked] + 0.02)
        return pick if pick is not None else None

    for k in range(n_frames):
        gain = 1.0 - lighting_drop * _smoothstep((k - 0.4 * n_frames) / (0.1 * n_frames))
        image = background.copy()
        cv2.fillConvexPoly(image, table_poly, (238, 236, 234))
        height_map = np.zeros((height, width), np.float32)
        table_mask = np.zeros((height, width), np.uint8)
        cv2.fillConvexPoly(table_mask, table_poly, 1)
        hand = hand_state(k)
        carried = hand is not None and hand[2]
        toy_masks, truth = [], []
        for i in range(n_toys):
            s1, s2, lift = xs[i], ys[i], 0.0
            if i == picked and (carried or k >= t_pick[3]):
                if not carried:  # gone with the hand
                    toy_masks.append(None)
                    truth.append(dict(id=i, centre_px=None, top_px=None, on_table=False, visible=False, height_m=np.nan))
                    continue
                s1, s2 = hand[0]
                lift = hand[1] - heights[i] - 0.02 + 0.02
            poly = scene.box_polygon(s1, s2, halves[i], heights[i] + lift)
            mask = np.zeros((height, width), np.uint8)
            cv2.fillConvexPoly(mask, poly.astype(np.int32), 1)
            top = scene.project(scene.point(s1, s2, heights[i] + lift))[0]
            rows, cols = np.nonzero(mask)
            if len(rows) == 0:  # carried out of the image
                toy_masks.append(None)
                truth.append(dict(id=i, centre_px=None, top_px=None, on_table=False, visible=False, height_m=np.nan))
                continue
            centroid = np.array([cols.mean(), rows.mean()])  # of the silhouette, what a blob centre sees
            toy_masks.append(mask)
            truth.append(dict(id=i, centre_px=centroid, top_px=top, on_table=lift < 0.01, visible=lift < 0.01,
                              height_m=float(heights[i] + lift)))
            if i != picked or not carried:
                image[mask > 0] = colours[i]
                height_map[mask > 0] = heights[i] + lift
        hand_mask = np.zeros((height, width), np.uint8)
        if hand is not None:
            centre = scene.project(scene.point(hand[0][0], hand[0][1], hand[1]))[0]
            radius = int(round(0.05 * scene.K[0, 0] / (scene.point(*hand[0], hand[1])[2])))
            elbow = np.array([centre[0] + 0.1 * width, height + 30.0])
            arm = np.zeros((height, width), np.uint8)
            cv2.line(arm, tuple(np.round(centre).astype(int)), tuple(np.round(elbow).astype(int)), 1,
                     thickness=max(6, int(1.2 * radius)))
            cv2.circle(hand_mask, tuple(np.round(centre).astype(int)), radius, 1, -1)
            image[arm > 0] = SLEEVE_BGR
            image[hand_mask > 0] = SKIN_BGR
            hand_mask |= arm
            height_map[hand_mask > 0] = hand[1] + 0.02
            if carried and toy_masks[picked] is not None:
                mask = toy_masks[picked]
                image[mask > 0] = colours[picked]  # held in front of the hand
                height_map[mask > 0] = truth[picked]["height_m"]
                hand_mask |= mask
        for i, t in enumerate(truth):
            if toy_masks[i] is None or not t["on_table"]:
                continue
            area = toy_masks[i].sum()
            covered = (toy_masks[i] & hand_mask).sum()
            t["visible"] = bool(covered < 0.5 * area)
        image = image * gain + rng.normal(0, noise_sigma, image.shape)
        video.frames.append(np.clip(image, 0, 255).astype(np.uint8))
        # depth: along each ray to the surface at height h: z = (h - H) / (up . r)
        z = (height_map - scene.camera_height) / denominator
        z = z + rng.normal(0, depth_noise_m, z.shape)
        z[(table_mask == 0) & (height_map == 0)] = (1.6 + rng.normal(0, depth_noise_m, z.shape))[
            (table_mask == 0) & (height_map == 0)]  # the floor beyond
        z[rng.random(z.shape) < hole_fraction] = np.nan
        video.depths.append(z.astype(np.float32))
        video.truth.append(truth)
        if video.picked_frame < 0 and not truth[picked]["on_table"]:
            video.picked_frame = k
    return video


def evaluate(video, tracker, threshold_px=10.0, with_depth=True):
    """Runs ``tracker`` (a rigsense.tracking.TableObjectTracker) over ``video``; CLEAR MOT against
    the visible toys. Tracks within ``threshold_px`` of an occluded or lifted toy are ignored
    (don't-care, as ignore regions in MOT benchmarks), neither matches nor false positives.
    Returns dict(mota, motp, id_switches, id_switches_visible (on toys never occluded or lifted),
    events, picked_detected)."""
    from . import tracking

    mot = tracking.ClearMot(threshold_px)
    always_visible = {t["id"] for t in video.truth[0]}
    for frame_truth in video.truth:
        always_visible -= {t["id"] for t in frame_truth if not t["visible"]}
    events = []
    last_positions = {}
    for k, (bgr, depth) in enumerate(zip(video.frames, video.depths)):
        frame = tracker.process(bgr, depth, video.K) if with_depth else tracker.process(bgr)
        ids, centres = frame.ids, frame.centres
        for i, c in zip(ids, centres):
            last_positions[int(i)] = c
        events.extend(frame.events)
        visible = [t for t in video.truth[k] if t["visible"]]
        dont_care = [t["centre_px"] for t in video.truth[k] if not t["visible"] and t["centre_px"] is not None]
        keep = [j for j in range(len(ids))
                if not any(np.linalg.norm(centres[j] - d) < threshold_px for d in dont_care)
                or any(np.linalg.norm(centres[j] - t["centre_px"]) < threshold_px for t in visible)]
        mot.add_frame([t["id"] for t in visible], np.array([t["centre_px"] for t in visible]).reshape(-1, 2),
                      [int(ids[j]) for j in keep], centres[keep].reshape(-1, 2))
    result = mot.result()
    switches = result["id_switches_of_truth"]
    result["id_switches_visible"] = int(sum(switches.get(i, 0) for i in always_visible))
    result["events"] = events
    picked_centre = video.truth[0][video.picked_id]["centre_px"]
    result["picked_detected"] = any(
        np.linalg.norm(last_positions.get(int(e[0]), np.array([1e9, 1e9])) - picked_centre) < 3 * threshold_px
        for e in events)
    result["false_pickups"] = sum(
        1 for e in events
        if np.linalg.norm(last_positions.get(int(e[0]), np.array([1e9, 1e9])) - picked_centre) >= 3 * threshold_px)
    return result


def print_evaluation(n_videos=20, **make_kwargs):
    """Prints MOTA / id switches / pick-up detection over ``n_videos`` seeded videos."""
    from . import tracking

    totals = dict(truth=0, misses=0, false_positives=0, id_switches=0, id_switches_visible=0, picked=0, false_pickups=0)
    for seed in range(n_videos):
        video = make_video(seed=seed, **make_kwargs)
        r = evaluate(video, tracking.TableObjectTracker())
        for key in ("truth", "misses", "false_positives", "id_switches", "id_switches_visible", "false_pickups"):
            totals[key] += r[key]
        totals["picked"] += int(r["picked_detected"])
        print(f"video {seed:2d}: toys {len(video.truth[0])}  MOTA {r['mota']:.3f}  MOTP {r['motp']:.2f} px  "
              f"misses {r['misses']}  FP {r['false_positives']}  id switches {r['id_switches']} "
              f"(on always-visible toys {r['id_switches_visible']})  pick-up found {r['picked_detected']}  "
              f"false pick-ups {r['false_pickups']}")
    mota = 1 - (totals["misses"] + totals["false_positives"] + totals["id_switches"]) / max(1, totals["truth"])
    print(f"all {n_videos} videos: MOTA {mota:.4f}  misses {totals['misses']}  FP {totals['false_positives']}  "
          f"id switches {totals['id_switches']} (always-visible toys {totals['id_switches_visible']})  "
          f"pick-ups found {totals['picked']}/{n_videos}  false pick-ups {totals['false_pickups']}")
