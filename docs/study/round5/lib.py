import os
os.environ.setdefault('OMP_NUM_THREADS','1'); os.environ.setdefault('OPENBLAS_NUM_THREADS','1')
import numpy as np, pickle
from scipy.cluster.hierarchy import linkage
from scipy.spatial.distance import squareform
from sklearn.metrics import adjusted_rand_score

def load(synth=None):
    d=pickle.load(open('/tmp/study/cache.pkl','rb'))
    if synth is None: return d
    return [t for t in d if t['synth']==synth]

def dist_series(P):
    # T x M x M distances, NaN where missing
    diff=P[:,:,None,:]-P[:,None,:,:]
    return np.sqrt((diff**2).sum(-1))

def ranges(D, lo=0.5, hi=99.5):
    T,M,_=D.shape
    n=np.sum(~np.isnan(D),axis=0)
    with np.errstate(all='ignore'):
        import warnings; warnings.simplefilter('ignore')
        q=np.nanpercentile(D,[lo,hi],axis=0)
    R=q[1]-q[0]
    minc=max(10,int(0.05*T))
    bad=(n<minc)
    np.fill_diagonal(bad,False)
    fin=R[~bad & ~np.eye(M,dtype=bool)]
    R[bad]=10*np.nanmax(fin)
    np.fill_diagonal(R,0.0)
    return R, n

def local_scale(R, knn=2):
    M=len(R)
    S=np.sort(R+np.diag(np.full(M,np.inf)),axis=1)
    return S[:,knn-1]

def range_affinity(R, knn=2):
    s=local_scale(R,knn); s=np.maximum(s,1e-9)
    A=np.exp(-R**2/np.outer(s,s)); np.fill_diagonal(A,0.0)
    return A

def kmeans_ff(X,k,iters=100):
    c0=np.argmax(((X-X.mean(0))**2).sum(1))
    C=[c0]; dmin=((X-X[c0])**2).sum(1)
    for _ in range(1,k):
        c=int(np.argmax(dmin)); C.append(c); dmin=np.minimum(dmin,((X-X[c])**2).sum(1))
    cen=X[C].copy(); lab=None
    for _ in range(iters):
        d=((X[:,None,:]-cen[None])**2).sum(-1); nl=d.argmin(1)
        if lab is not None and np.all(nl==lab): break
        lab=nl
        for j in range(k):
            if np.any(lab==j): cen[j]=X[lab==j].mean(0)
    return lab

def eig_k(A, kmin=2, kmax=None):
    M=len(A); dg=A.sum(1); dg=np.maximum(dg,1e-300)
    Dm=1/np.sqrt(dg); Ls=Dm[:,None]*A*Dm[None,:]
    w,V=np.linalg.eigh(Ls)     # ascending of Ls -> descending of Laplacian
    lam=1-w[::-1]; V=V[:,::-1]
    if kmax is None: kmax=M-1
    gaps=[lam[k]-lam[k-1] for k in range(kmin,kmax+1)]  # lam[k] is (k+1)th
    k=kmin+int(np.argmax(gaps))
    return k, lam, V

def spectral(A, k=None):
    kk,lam,V=eig_k(A)
    if k is None: k=kk
    X=V[:,:k]; X=X/np.maximum(np.linalg.norm(X,axis=1,keepdims=True),1e-300)
    return kmeans_ff(X,k), k

def gap_split(lab, R, c=4.0, floor=1.0):
    M=len(R)
    Rn=R+np.diag(np.full(M,np.inf))
    rec_med=np.median(Rn.min(1))
    out=-np.ones(M,int); nxt=[0]
    def rec(idx):
        if len(idx)>=3:
            sub=R[np.ix_(idx,idx)]
            sn=sub+np.diag(np.full(len(idx),np.inf))
            med=np.median(sn.min(1))
            Z=linkage(squareform(sub,checks=False),'average')
            top=Z[-1,2]
            if top>c*max(med,floor*rec_med):
                from scipy.cluster.hierarchy import fcluster
                f=fcluster(Z,2,'maxclust')
                rec(idx[f==1]); rec(idx[f==2]); return
        out[idx]=nxt[0]; nxt[0]+=1
    for g in np.unique(lab): rec(np.where(lab==g)[0])
    return out

def score(t, lab):
    L=t['labels']; tr=t['truth']
    ii=[i for i,l in enumerate(L) if l in tr]
    return adjusted_rand_score([tr[L[i]] for i in ii],[lab[i] for i in ii])

def truth_ids(t):
    L=t['labels']; tr=t['truth']; names=sorted(set(tr.values()))
    return np.array([names.index(tr[l]) if l in tr else -1 for l in L])

def baseline(R, split=True):
    A=range_affinity(R)
    lab,k=spectral(A)
    if split: lab=gap_split(lab,R)
    return lab
