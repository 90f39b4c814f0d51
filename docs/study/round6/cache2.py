import os
os.environ['OMP_NUM_THREADS']='1'
import fbm, json, glob, numpy as np, pickle
from sklearn.metrics import adjusted_rand_score
files=sorted(f for f in glob.glob('/work/shared/data/**/*.truth.json',recursive=True) if 'Static' not in f)
files+=sorted(glob.glob('docs/truth/**/*.truth.json',recursive=True))
files+=sorted(glob.glob('/tmp/study/synth/*.truth.json'))
out=[]
for tf in files:
    t=json.load(open(tf))
    if tf.startswith('docs/truth/'): path='/work/shared/data/'+tf[len('docs/truth/'):-len('.truth.json')]
    else:
        path=tf[:-len('.truth.json')]
        if not os.path.exists(path): path=tf.replace('.truth.json','.trc')
    rec=fbm.read(path); m=fbm.infer(rec)
    used=[l for s in m.segments for l in s]
    idx=[rec.labels.index(l) for l in used]
    order=sorted(range(len(used)),key=lambda a:idx[a]); used=[used[a] for a in order]; idx=[idx[a] for a in order]
    P=np.asarray(rec.points)[:,idx,:].astype(np.float64)
    ign=set(t.get('ignore',[]))
    truth={l:s for s,ls in t['segments'].items() for l in ls if l not in ign}
    parents=t['parents']
    lab2seg={l:i for i,s in enumerate(m.segments) for l in s}
    ls=[l for l in used if l in truth]
    ari=adjusted_rand_score([truth[l] for l in ls],[lab2seg[l] for l in ls])
    name=os.path.basename(path)
    group='synth' if path.startswith('/tmp') else ('other' if 'c3d.org' in path else 'dev')
    print(group,name,P.shape,'k',len(m.segments),'true',len(t['segments']),'fbm ARI %.3f'%ari)
    out.append(dict(name=name,labels=used,P=P,rate=rec.rate,truth=truth,parents=parents,nseg=len(t['segments']),fbm_ari=ari,fbm_k=len(m.segments),synth=group=='synth',group=group,fbm_lab=[lab2seg[l] for l in used]))
pickle.dump(out,open('/tmp/study/cache2.pkl','wb'))
