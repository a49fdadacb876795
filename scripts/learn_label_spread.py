#!/usr/bin/env python3
"""Label spread of a data set in the paper's npy format (docs/learn.md).

For each session: the mean distance [px at 64x36] from its labels to the geometric median of its
own labels, i.e. the error of the best constant point fitted on that session's labels (an oracle
that looks at the labels it is scored on). No constant predictor can do better on that session;
the issue's mean-error target (<= ~11.6 px leave-one-session-out) asks a planner to beat it by
30 %.

Then the frames whose colour and depth are byte for byte identical to another frame of their
session, with both labels. For two labels a, b of one input, any prediction p has
|p - a| + |p - b| >= |a - b| (triangle inequality), so no planner, whatever it computes from the
input, can average less than |a - b| / 2 over such a pair.

Pure Python (no numpy). Usage: scripts/learn_label_spread.py ../shared/data/real_bags
"""
import math, struct, sys, glob, os
import npy_file
def frames(p):
    """The per-frame byte strings of an (N, ...) array."""
    h,d=npy_file.read(p); n=h['shape'][0]; step=len(d)//n
    return [d[i*step:(i+1)*step] for i in range(n)]
def load(p):
    """The rows of an (N, C) float64 label array."""
    h,d=npy_file.read(p)
    assert h['descr']=='<f8', p + ': labels are not float64'
    n=len(d)//8
    v=struct.unpack('<%dd'%n,d); c=h['shape'][1]
    return [v[i*c:(i+1)*c] for i in range(h['shape'][0])]
def gmed(pts):
    x=sum(p[0] for p in pts)/len(pts); y=sum(p[1] for p in pts)/len(pts)
    for _ in range(500):
        w=[1/max(1e-9,math.hypot(p[0]-x,p[1]-y)) for p in pts]
        x2=sum(wi*p[0] for wi,p in zip(w,pts))/sum(w); y2=sum(wi*p[1] for wi,p in zip(w,pts))/sum(w)
        x,y=x2,y2
    return x,y
d=sys.argv[1]; tot=0; n=0; allp=[]
per={}
files=sorted(glob.glob(os.path.join(d,'grasp_targets_*.npy')),
             key=lambda f: int(os.path.basename(f)[14:-4]))
if not files: sys.exit('no grasp_targets_K.npy in ' + d)
for f in files:
    k=int(os.path.basename(f)[14:-4]); L=load(f); per[k]=L; allp+=L
tot=0
for k,L in per.items():
    x,y=gmed(L); e=sum(math.hypot(p[0]-x,p[1]-y) for p in L)
    tot+=e; print('session',k,'frames',len(L),'oracle constant px',round(e/len(L),2))
print('pooled, per-session oracle constant:',round(tot/len(allp),2),'frames',len(allp))
x,y=gmed(allp); print('one oracle constant for all 259:',round(sum(math.hypot(p[0]-x,p[1]-y) for p in allp)/len(allp),2))

# Identical inputs with different labels: a floor under any planner's error on those frames.
pairs=[]
for k,L in per.items():
    rgb=frames(os.path.join(d,'rgb_frames_%d.npy'%k)); dep=frames(os.path.join(d,'depth_frames_%d.npy'%k))
    for i in range(len(L)):
        for j in range(i+1,len(L)):
            if rgb[i]==rgb[j] and dep[i]==dep[j]:
                dist=math.hypot(L[i][0]-L[j][0],L[i][1]-L[j][1]); pairs.append(dist)
                print('session',k,'frames',i,j,'identical colour and depth; labels',
                      [round(v) for v in L[i]],[round(v) for v in L[j]],'apart',round(dist,1),'px')
if pairs:
    print('identical pairs:',len(pairs),'; least mean error any planner can have on their',2*len(pairs),
          'frames:',round(sum(pairs)/len(pairs)/2,2),'px')
else:
    print('no two frames of a session are identical')
