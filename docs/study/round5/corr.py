from lib import *
from scipy.ndimage import uniform_filter1d

def series(D, rate, mode='level', tau=0.1):
    if mode=='level': return D
    lag=max(1,int(round(tau*rate)))
    return D[lag:]-D[:-lag]

def third_cov(X):
    """X: T x M x M series (NaN missing), symmetric. returns for every (i,j,k):
    cov(X_ik, X_jk), var_ik, var_jk over frames where all present.  Uses pairwise-complete
    over the two series (i,k),(j,k). Returns C[k,i,j], V1[k,i,j] (var of X_ik on common), V2"""
    T,M,_=X.shape
    C=np.zeros((M,M,M)); V1=np.zeros((M,M,M)); V2=np.zeros((M,M,M)); N=np.zeros((M,M,M))
    for k in range(M):
        Y=X[:,:,k]; W=(~np.isnan(Y)).astype(float); Y0=np.nan_to_num(Y)
        n=W.T@W; sx=Y0.T@W; sxx=(Y0**2).T@W; sxy=Y0.T@Y0
        with np.errstate(all='ignore'):
            mx=sx/n; my=sx.T/n
            C[k]=sxy/n-mx*my; V1[k]=sxx/n-mx**2; V2[k]=sxx.T/n-my**2
        N[k]=n
    return C,V1,V2,N

def corr_affinity(X, form='wabs', minn=10):
    C,V1,V2,N=third_cov(X)
    M=X.shape[1]
    V1=np.maximum(V1,0); V2=np.maximum(V2,0)
    valid=(N>=minn)
    idx=np.arange(M)
    valid[idx,idx,:]=False; valid[idx,:,idx]=False  # k==i or k==j
    valid[:,idx,idx]=False
    sd=np.sqrt(V1*V2)
    C=np.where(valid,C,0); sd=np.where(valid,sd,0)
    if form=='wabs': S=np.abs(C).sum(0)/np.maximum(sd.sum(0),1e-300)
    elif form=='wsigned': S=C.sum(0)/np.maximum(sd.sum(0),1e-300)
    elif form=='rv': S=np.abs(C).sum(0)/np.sqrt(np.maximum((np.where(valid,V1,0)).sum(0)*(np.where(valid,V2,0)).sum(0),1e-300))
    elif form=='meanabs':
        with np.errstate(all='ignore'): r=np.where(valid&(sd>0),np.abs(C)/sd,0)
        S=r.sum(0)/np.maximum(valid.sum(0),1)
    elif form=='wr2':
        with np.errstate(all='ignore'): r2=np.where(valid&(sd>0),C**2/sd**2,0)
        S=(r2*sd).sum(0)/np.maximum(sd.sum(0),1e-300)
    np.fill_diagonal(S,0)
    return S
