package ray2.accel;

import java.util.Arrays;
import java.util.Comparator;

import ray2.IntersectionRecord;
import ray2.Ray;
import ray2.surface.Surface;

/**
 * A binary BVH over the surfaces' world bounds, split at the median of their centres along
 * the longest axis, leaves of at most 10 surfaces: the design of the course's Ray 1 BVH
 * (absent from its snapshot; ray2's scripts/framework-speed supplies it).
 */
public class Bvh implements AccelStruct {
	public static long hitCount = 0, missCount = 0;
	static final int MAX_LEAF = 10;
	Surface[] s = new Surface[0];
	Node root;

	static class Node {
		final double[] lo = new double[3], hi = new double[3];
		Node left, right;
		int start, end;
	}

	static double c(egl.math.Vector3d v, int k) { return k == 0 ? v.x : k == 1 ? v.y : v.z; }

	public void build(Surface[] surfaces) {
		s = surfaces;
		root = s.length == 0 ? null : build(0, s.length);
	}

	Node build(int start, int end) {
		Node n = new Node();
		n.start = start;
		n.end = end;
		double[] clo = new double[3], chi = new double[3];
		for (int k = 0; k < 3; k++) {
			n.lo[k] = clo[k] = Double.POSITIVE_INFINITY;
			n.hi[k] = chi[k] = Double.NEGATIVE_INFINITY;
		}
		for (int i = start; i < end; i++)
			for (int k = 0; k < 3; k++) {
				n.lo[k] = Math.min(n.lo[k], c(s[i].getMinBound(), k));
				n.hi[k] = Math.max(n.hi[k], c(s[i].getMaxBound(), k));
				clo[k] = Math.min(clo[k], c(s[i].getAveragePosition(), k));
				chi[k] = Math.max(chi[k], c(s[i].getAveragePosition(), k));
			}
		if (end - start <= MAX_LEAF) return n;
		int axis = 0;
		for (int k = 1; k < 3; k++) if (chi[k] - clo[k] > chi[axis] - clo[axis]) axis = k;
		final int a = axis;
		Arrays.sort(s, start, end, Comparator.comparingDouble(x -> c(x.getAveragePosition(), a)));
		int mid = (start + end) / 2;
		n.left = build(start, mid);
		n.right = build(mid, end);
		return n;
	}

	boolean hits(Node n, Ray r) {
		double t0 = r.start, t1 = r.end;
		for (int k = 0; k < 3; k++) {
			double o = c(r.origin, k), inv = 1.0 / c(r.direction, k);
			double a = (n.lo[k] - o) * inv, b = (n.hi[k] - o) * inv;
			if (a > b) { double t = a; a = b; b = t; }
			t0 = Math.max(t0, a);
			t1 = Math.min(t1, b);
		}
		return t0 <= t1;
	}

	public boolean intersect(IntersectionRecord outRecord, Ray rayIn, boolean anyIntersection) {
		if (root == null) return false;
		Ray ray = new Ray(rayIn);
		IntersectionRecord tmp = new IntersectionRecord();
		boolean found = false;
		Node[] stack = new Node[128];
		int top = 0;
		stack[top++] = root;
		while (top > 0) {
			Node n = stack[--top];
			if (!hits(n, ray)) { missCount++; continue; }
			hitCount++;
			if (n.left == null) {
				for (int i = n.start; i < n.end; i++)
					if (s[i].intersect(tmp, ray)) {
						if (anyIntersection) return true;
						found = true;
						ray.end = tmp.t;
						outRecord.set(tmp);
					}
			} else {
				stack[top++] = n.right;
				stack[top++] = n.left;
			}
		}
		return found;
	}
}
