from lib import *
from robust_eval import subwindows
from scipy.cluster.hierarchy import linkage, fcluster
import warnings, sys; warnings.simplefilter('ignore')
def consensus(D, nrep=20, block_s=1.0, rate=100, seed=0):
    T,M,_=D.shape; rng=np.random.default_rng(seed)
    bl=max(5,int(round(block_s*rate))); nb=int(np.ceil(T/bl))
    CA=np.zeros((M,M))
    for r in range(nrep):
        starts=rng.integers(0,max(1,T-bl+1),nb)
        idx=np.concatenate([np.arange(s,min(T,s+bl)) for s in starts])[:T]
        R,_=ranges(D[idx]); lab=baseline(R)
        CA+=(lab[:,None]==lab[None,:])
    CA/=nrep
    Z=linkage(squareform(1-CA,checks=False),'average')
    return fcluster(Z,0.5,'distance'), CA
from scipy.spatial.distance import squareform
if __name__=='__main__':
    rows=[]
    for t in load(False):
        for nm,u in subwindows(t, n=4):
            D=dist_series(u['P']); R,_=ranges(D); b=score(u,baseline(R))
            lab,CA=consensus(D,rate=u['rate'])
            rows.append((t['name'],nm,b,score(u,lab)))
            print('%-22s %-6s base %.3f consensus %.3f'%(t['name'][:22],nm,b,rows[-1][3]),flush=True)
    d=np.array([r[3]-r[2] for r in rows]); print('mean diff %+.3f wins %d losses %d; full-only base %.3f cons %.3f'%(d.mean(),(d>1e-9).sum(),(d<-1e-9).sum(),np.mean([r[2] for r in rows if r[1]=='full']),np.mean([r[3] for r in rows if r[1]=='full'])))
