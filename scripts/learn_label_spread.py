#!/usr/bin/env python3
"""Label spread of a data set in the paper's npy format (docs/learn.md, session 6).

For each session: the mean distance [px at 64x36] from its labels to the geometric median of its
own labels, i.e. the error of the best constant point fitted on that session's labels (an oracle
that looks at the labels it is scored on). No constant predictor can do better on that session;
the issue's mean-error target (<= ~11.6 px leave-one-session-out) asks a planner to beat it by
30 %. Pure Python (no numpy). Usage: scripts/learn_label_spread.py ../shared/data/real_bags
"""
import struct, ast, math, sys, glob, os
def load(p):
    b=open(p,'rb').read()
    assert b[:6]==b'\x93NUMPY'
    hl=struct.unpack('<H',b[8:10])[0]; h=ast.literal_eval(b[10:10+hl].decode())
    assert h['descr']=='<f8'
    d=b[10+hl:]; n=len(d)//8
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
