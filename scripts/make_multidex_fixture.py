#!/usr/bin/python3
"""Writes the small MultiDex-layout files the import/export tests read.

MultiDex (GenDexGrasp) ships two PyTorch pickles:
  <grasps>.pt               {'info': {robot: {...counts...}}, 'metadata': [(q, object, robot), ...]}
  object_point_clouds.pt    {object: Tensor[2048, 3]}
q is root translation (3) + the first two columns of the root rotation (6) + the joint angles.

Run with Debian's python3-torch:  /usr/bin/python3 scripts/make_multidex_fixture.py tests/fixtures/multidex
The files are committed, so the tests do not need Python. LibTorch 1.13 cannot read a dict with
exactly one entry (Python writes it with the SETITEM opcode), so every dict here has two or more,
except in one_entry.pt, which exists to test that error.
"""
import math
import os
import sys

import torch

DOF = {"ezgripper": 4, "barrett": 8}
POINTS = 2048


def box_cloud(gen):
    # Points on the faces of a 6 x 4 x 3 cm box, faces chosen by area.
    half = torch.tensor([0.03, 0.02, 0.015])
    areas = torch.tensor([half[1] * half[2], half[0] * half[2], half[0] * half[1]]).repeat(2)
    face = torch.multinomial(areas, POINTS, replacement=True, generator=gen)
    p = (torch.rand(POINTS, 3, generator=gen) * 2 - 1) * half
    axis = face % 3
    sign = torch.where(face < 3, 1.0, -1.0)
    p[torch.arange(POINTS), axis] = sign * half[axis]
    return p


def ball_cloud(gen):
    d = torch.randn(POINTS, 3, generator=gen)
    return 0.025 * d / d.norm(dim=1, keepdim=True)


def rotation(gen):
    # A random rotation from a normalised quaternion.
    w, x, y, z = (torch.randn(4, generator=gen) / 1).tolist()
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return torch.tensor([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                         [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                         [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def grasp_q(robot, gen):
    r = rotation(gen)
    t = 0.1 * (torch.rand(3, generator=gen) - 0.5)
    joints = 0.5 * torch.rand(DOF[robot], generator=gen)
    return torch.cat([t, r[:, 0], r[:, 1], joints]).float()


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "tests/fixtures/multidex"
    os.makedirs(out, exist_ok=True)
    gen = torch.Generator().manual_seed(7)
    clouds = {"fixture+box": box_cloud(gen), "fixture+ball": ball_cloud(gen)}
    metadata, info = [], {}
    for robot in ("ezgripper", "barrett"):
        per_object = {}
        for name in clouds:
            count = 3 if robot == "ezgripper" else 2
            for _ in range(count):
                metadata.append((grasp_q(robot, gen), name, robot))
            per_object[name] = count
        info[robot] = {"num_total": sum(per_object.values()), "num_upper_object": max(per_object.values()),
                       "num_per_object": per_object}
    torch.save({"info": info, "metadata": metadata}, os.path.join(out, "multidex_small.pt"))
    torch.save(clouds, os.path.join(out, "object_point_clouds.pt"))
    # A q one value short for its hand.
    bad = [(grasp_q("ezgripper", gen)[:-1], "fixture+box", "ezgripper"), metadata[1]]
    torch.save({"info": info, "metadata": bad}, os.path.join(out, "wrong_q_size.pt"))
    # A dict with one entry, which LibTorch 1.13 cannot read.
    torch.save({"fixture+box": clouds["fixture+box"]}, os.path.join(out, "one_entry.pt"))


if __name__ == "__main__":
    main()
