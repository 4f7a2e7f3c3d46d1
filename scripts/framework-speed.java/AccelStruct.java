package ray2.accel;

import ray2.IntersectionRecord;
import ray2.Ray;
import ray2.surface.Surface;

/** What the framework's Scene needs of an acceleration structure (absent from its snapshot; ray2's scripts/framework-speed supplies it). */
public interface AccelStruct {
	void build(Surface[] surfaces);
	boolean intersect(IntersectionRecord outRecord, Ray rayIn, boolean anyIntersection);
}
