"""Offscreen RGB + metric depth of the scene's fixed cameras in one pass, at any size.

A frame is rendered directly at the size asked for (a full 640 x 480 software-rendered
frame costs 50-60 ms here; the scene is small, so the cost goes with the pixel count),
with one sample per pixel and no shadows. ``box`` narrows the frustum to a sub-rectangle of
the camera's calibrated 640 x 480 image (the crops of insertbench.perception.crop); without
it the whole field of view is rendered, at the aspect ratio of ``width`` x ``height``
(MuJoCo's ``fovy`` is vertical).
"""

from __future__ import annotations

import mujoco
import numpy as np

from insertbench.gl import gl_errors

FULL_W, FULL_H = 640, 480  # the calibrated image a box is a part of


class CameraRenderer:
    """Renders ``width`` x ``height`` RGB and metric depth of any fixed camera, both read
    from one frame (``mujoco.Renderer`` needs a pass for each). One GL context serves every
    camera of the model."""

    def __init__(self, m: mujoco.MjModel, width: int, height: int):
        if width > m.vis.global_.offwidth or height > m.vis.global_.offheight:
            raise ValueError(f"render size {width} x {height} exceeds the offscreen framebuffer "
                             f"({m.vis.global_.offwidth} x {m.vis.global_.offheight})")
        self.m, self.width, self.height = m, width, height
        self._gl: mujoco.GLContext | None = None  # created lazily: a GL context per process
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._option = mujoco.MjvOption()
        self._rect = mujoco.MjrRect(0, 0, width, height)
        # Reversed-Z depth buffer -> metres along the optical axis: d / (z + c), mujoco.Renderer's
        # formula, with its float32 constants.
        near, far = np.float32(m.vis.map.znear * m.stat.extent), np.float32(m.vis.map.zfar * m.stat.extent)
        self._depth_c = np.float32(-0.5) * (-(far + near) / (far - near)) - np.float32(0.5)
        self._depth_d = np.float32(-0.5) * (-(np.float32(2) * far * near) / (far - near))

    def _open(self) -> None:
        with gl_errors():
            gl = mujoco.GLContext(self.width, self.height)
            gl.make_current()
            self._scene = mujoco.MjvScene(self.m, maxgeom=10000)
            # No multisampling: the depth resolved from a multisampled buffer reads 0.7-0.9 mm short
            # of the geometry (measured against mj_ray), and one sample per pixel halves the cost.
            samples, self.m.vis.quality.offsamples = self.m.vis.quality.offsamples, 0
            try:
                self._context = mujoco.MjrContext(self.m, mujoco.mjtFontScale.mjFONTSCALE_150.value)
            finally:
                self.m.vis.quality.offsamples = samples
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN.value, self._context)
        self._context.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR  # reversed Z, as mujoco.Renderer
        self._gl = gl  # open only once everything above exists (close() frees it all)

    def _frustum(self, box) -> None:
        u0, v0, u1, v1 = box
        for cam in self._scene.camera:
            top, bottom = cam.frustum_top, cam.frustum_bottom
            half_w = top * FULL_W / FULL_H
            height = top - bottom
            cam.frustum_center = half_w * ((u0 + u1) / FULL_W - 1.0)
            cam.frustum_width = half_w * (u1 - u0) / FULL_W
            cam.frustum_top = bottom + height * (1.0 - v0 / FULL_H)
            cam.frustum_bottom = bottom + height * (1.0 - v1 / FULL_H)

    def render_camera(self, d: mujoco.MjData, camera_id: int, box=None) -> tuple[np.ndarray, np.ndarray]:
        """(rgb uint8 (H, W, 3), depth float32 metres (H, W)) of camera ``camera_id``: its
        whole view, or the sub-rectangle ``box`` = (u0, v0, u1, v1) of its 640 x 480 image."""
        if self._gl is None:
            self._open()
        self._gl.make_current()
        self._camera.fixedcamid = camera_id
        mujoco.mjv_updateScene(self.m, d, self._option, None, self._camera, mujoco.mjtCatBit.mjCAT_ALL.value,
                               self._scene)
        self._scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False  # shadows cost most of a frame
        if box is not None:
            self._frustum(box)
        mujoco.mjr_render(self._rect, self._scene, self._context)
        rgb = np.empty((self.height, self.width, 3), np.uint8)
        z = np.empty((self.height, self.width), np.float32)
        mujoco.mjr_readPixels(rgb, z, self._rect, self._context)
        depth = self._depth_d / (z.astype(np.float64) + self._depth_c)
        # GL's rows run bottom-up; copies, so that the images are C-contiguous (torch.from_numpy).
        return np.ascontiguousarray(rgb[::-1]), np.ascontiguousarray(depth[::-1], dtype=np.float32)

    def close(self) -> None:
        if self._gl is not None:
            self._gl.make_current()
            self._context.free()
            self._gl.free()
            self._gl = None
