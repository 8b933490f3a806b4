# One contact in Yade 2023.02a's Polyhedra module, to compare with ballast's volumetric law (never in CI):
#   yade -n -x -j1 scripts/peer-one-contact.py
# A 20 mm cube pressed 1 mm into two facets (z = 0), and a 20 mm cube pressed 1 mm into another cube by a
# side face; k_v 1e10 per material, so 5e9 N/m^3 per pair. Prints RESULT lines: force, overlap volume,
# normal. Expected from the law: F = 5e9 x 4e-7 = 2000 N along the face normal.
import math
from yade import polyhedra_utils
kv=1e10
def mat(): return PolyhedraMat(density=2700., young=kv, poisson=2*2e5/kv, frictionAngle=math.atan(0.6), IsSplitable=False, strength=1e30)
m=mat()
a=0.02; d=0.001
# cube of side a, bottom at z=-d (overlapping a facet square at z=0 by d)
v=[(x,y,z) for x in (-a/2,a/2) for y in (-a/2,a/2) for z in (-d, a-d)]
c=polyhedra_utils.polyhedra(m, v=v, fixed=True)
cid=O.bodies.append(c)
f=O.bodies.append([facet([(-0.1,-0.1,0),(0.1,-0.1,0),(0.1,0.1,0)],material=m,fixed=True), facet([(-0.1,-0.1,0),(0.1,0.1,0),(-0.1,0.1,0)],material=m,fixed=True)])
# a second cube pressed into a fixed cube by d (side faces)
v2=[(x,y,z) for x in (0.05,0.05+a) for y in (-a/2,a/2) for z in (0,a)]
v3=[(x,y,z) for x in (0.05+a-d,0.05+2*a-d) for y in (-a/2,a/2) for z in (0,a)]
c2=O.bodies.append(polyhedra_utils.polyhedra(m, v=v2, fixed=True)); c3=O.bodies.append(polyhedra_utils.polyhedra(m, v=v3, fixed=True))
O.engines=[ForceResetter(), InsertionSortCollider([Bo1_Polyhedra_Aabb(), Bo1_Facet_Aabb()]),
  InteractionLoop([Ig2_Facet_Polyhedra_PolyhedraGeom(), Ig2_Polyhedra_Polyhedra_PolyhedraGeom()],[Ip2_PolyhedraMat_PolyhedraMat_PolyhedraPhys()],[Law2_PolyhedraGeom_PolyhedraPhys_Volumetric()]),
  NewtonIntegrator(damping=0.3, gravity=(0,0,0))]
O.dt=1e-6
O.run(2, True)
V=a*a*d
print('RESULT facet-cube force', O.forces.f(cid), 'expected kv_pair V =', kv/2*V, 'V', V)
print('RESULT cube-cube force', O.forces.f(c3), 'expected', kv/2*V)
for i in O.interactions:
    print('RESULT inter', i.id1, i.id2, 'penetrationVolume', getattr(i.geom,'penetrationVolume',None), 'normal', i.geom.normal, 'kn', getattr(i.phys,'kn',None))
