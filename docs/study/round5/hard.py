from corr import *
from sklearn.metrics import roc_auc_score
from scipy.ndimage import uniform_filter1d
import warnings; warnings.simplefilter('ignore')
def movavg(D,w):
    # nan-aware moving average along time
    W=(~np.isnan(D)).astype(float); X=np.nan_to_num(D)
    a=uniform_filter1d(X,w,axis=0,mode='nearest'); b=uniform_filter1d(W,w,axis=0,mode='nearest')
    out=a/np.maximum(b,1e-9); out[np.isnan(D)]=np.nan; return out
def prange(X): 
    q=np.nanpercentile(X,[0.5,99.5],axis=0); return q[1]-q[0]
tab=[]
for t in load():
    D=dist_series(t['P']); R,n=ranges(D); tid=truth_ids(t); M=len(R)
    SD=np.nanstd(D,axis=0)
    w=max(3,int(round(0.25*t['rate'])))
    Dl=movavg(D,w); Rslow=prange(Dl); Rfast=prange(D-Dl)
    Cl=corr_affinity(series(D,t['rate'],'level'),'meanabs'); Cd=corr_affinity(series(D,t['rate'],'diff'),'meanabs')
    feats={'R':R,'SD':SD,'Rslow':Rslow,'Rfast':Rfast,'1-Cl':1-Cl,'1-Cd':1-Cd,'R(1-Cd)':R*(1-Cd),'Rfast/R':Rfast/np.maximum(R,1e-9)}
    # hard set: each labelled marker's 3 nearest labelled by R
    ii=np.where(tid>=0)[0]; pairs=set()
    for i in ii:
        o=[j for j in np.argsort(R[i]) if j!=i and tid[j]>=0][:3]
        for j in o: pairs.add((min(i,j),max(i,j)))
    pairs=sorted(pairs); y=np.array([tid[i]==tid[j] for i,j in pairs])
    row={'name':t['name'][:16],'n':len(pairs),'same':y.mean()}
    for k,F in feats.items():
        v=np.array([F[i,j] for i,j in pairs]); v=np.nan_to_num(v,nan=1e9)
        row[k]=roc_auc_score(y,-v) if 0<y.mean()<1 else np.nan
    tab.append(row)
    print(' '.join(f'{k} {v:.3f}' if isinstance(v,float) else f'{k} {v}' for k,v in row.items()),flush=True)
import pandas as pd
