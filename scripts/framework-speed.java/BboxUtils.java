package ray2.accel;

import egl.math.Vector3d;
import ray2.surface.Box;
import ray2.surface.Cylinder;
import ray2.surface.Sphere;
import ray2.surface.Surface;
import ray2.surface.Triangle;

/** World-space bounds of the framework's surfaces (absent from its snapshot; ray2's scripts/framework-speed supplies it). */
public class BboxUtils {
	static void set(Surface s, Vector3d[] points) {
		Vector3d lo = new Vector3d(Double.POSITIVE_INFINITY, Double.POSITIVE_INFINITY, Double.POSITIVE_INFINITY);
		Vector3d hi = new Vector3d(Double.NEGATIVE_INFINITY, Double.NEGATIVE_INFINITY, Double.NEGATIVE_INFINITY);
		for (Vector3d p : points) {
			Vector3d w = new Vector3d(p);
			if (s.tMat != null) s.tMat.mulPos(w);
			lo.set(Math.min(lo.x, w.x), Math.min(lo.y, w.y), Math.min(lo.z, w.z));
			hi.set(Math.max(hi.x, w.x), Math.max(hi.y, w.y), Math.max(hi.z, w.z));
		}
		s.minBound = lo;
		s.maxBound = hi;
		s.averagePosition = new Vector3d(lo).add(hi).mul(0.5);
	}

	static void box(Surface s, Vector3d lo, Vector3d hi) {
		Vector3d[] c = new Vector3d[8];
		for (int i = 0; i < 8; i++)
			c[i] = new Vector3d((i & 1) == 0 ? lo.x : hi.x, (i & 2) == 0 ? lo.y : hi.y, (i & 4) == 0 ? lo.z : hi.z);
		set(s, c);
	}

	public static void triangleBBox(Triangle t) {
		Vector3d[] v = new Vector3d[3];
		for (int k = 0; k < 3; k++) v[k] = new Vector3d(t.owner.getMesh().getPosition(t.face, k));
		set(t, v);
	}

	public static void sphereBBox(Sphere s) {
		Vector3d r = new Vector3d(s.radius, s.radius, s.radius);
		box(s, new Vector3d(s.center).sub(r), new Vector3d(s.center).add(r));
	}

	public static void cylinderBBox(Cylinder c) {
		Vector3d r = new Vector3d(c.radius, c.radius, c.height / 2);
		box(c, new Vector3d(c.center).sub(r), new Vector3d(c.center).add(r));
	}

	public static void boxBBx(Box b) {
		box(b, b.minPt, b.maxPt);
	}
}
