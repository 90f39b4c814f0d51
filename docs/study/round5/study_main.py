"""FBM segmentation study, round 5: main table (full dev trials + synthetic rigs).
Run: OMP_NUM_THREADS=1 /tmp/fbmvenv/bin/python /tmp/study/study_main.py   (cache.py first)
Robustness over sub-windows: robust_eval.py dev|syn."""
from lib import *
from corr import series, corr_affinity
from coh_pipe import coh_matrix
from sym import *
from symops import *
from win_pipe import win_range, R_from, edges_s
from consensus import consensus
import warnings; warnings.simplefilter('ignore')
cols=['fbm','base','C*A','C-only','A*A_C','cohL','cohD','symRmax*','symMeet','symMeet*','win1s','consens']
rows=[]
for t in load():
    D=dist_series(t['P']); R,n=ranges(D); A=range_affinity(R)
    r={}; k={}
    def put(name,lab): r[name]=score(t,lab); k[name]=len(set(lab))
    r['fbm']=t['fbm_ari']; k['fbm']=t['fbm_k']
    lab0=baseline(R); put('base',lab0)
    C=corr_affinity(series(D,t['rate'],'diff'),'meanabs'); Dc=1-C; np.fill_diagonal(Dc,0); AC=range_affinity(Dc)
    for nm,AA in (('C*A',A*C),('C-only',AC),('A*A_C',A*AC)):
        lab,_=spectral(AA); put(nm,gap_split(lab,R))
    put('cohL',baseline(R*(1+coh_matrix(series(D,t['rate'],'level'),R,2))))
    put('cohD',baseline(R*(1+coh_matrix(series(D,t['rate'],'diff'),R,2))))
    pn=name_pairing(t['labels'])
    put('symRmax*',baseline(np.maximum(R,R[np.ix_(pn,pn)])))
    pv,V=mirror_pairing(t['P']); Dm=median_dist(D); pf=verify2(refine_pairing(pv,A,Dm,R),A,Dm,R,1.0)
    put('symMeet',meet_partial(lab0,pf,R)); put('symMeet*',meet_partial(lab0,pn,R))
    Rw,cnt=win_range(D,edges_s(len(D),t['rate'],1.0)); put('win1s',baseline(R_from(Rw,cnt,R)))
    lab,_=consensus(D,rate=t['rate']); put('consens',lab)
    rows.append((t['name'],t['nseg'],r,k))
    print('%-20s true k %2d | '%(t['name'][:20],t['nseg'])+' '.join('%s %.3f(%d)'%(c,r[c],k[c]) for c in cols),flush=True)
isyn=lambda n:n.startswith(('arm_','human','quad','walk'))
print()
print('%-22s'%'trial'+''.join('%10s'%c for c in cols))
for nm,ns,r,k in rows: print('%-22s'%nm[:22]+''.join('%10.3f'%r[c] for c in cols))
for g,f in (('dev mean',lambda n:not isyn(n)),('dev min',None),('synthetic mean',isyn),('synthetic min',None)):
    if f is None: continue
    v=[r for nm,ns,r,k in rows if f(nm)]
    print('%-22s'%g+''.join('%10.3f'%np.mean([x[c] for x in v]) for c in cols))
    print('%-22s'%g.replace('mean','min')+''.join('%10.3f'%np.min([x[c] for x in v]) for c in cols))
