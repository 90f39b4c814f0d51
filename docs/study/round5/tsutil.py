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
