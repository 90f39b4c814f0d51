# One-off generator of the label maps in docs/truth (kept out of the repo; the JSON files are the record).
import json, os, subprocess
DATA='/work/shared/data'
OUT='docs/truth'
FBM='target/release/fbm'
def labels(rel):
    out=subprocess.run([FBM,'info',os.path.join(DATA,'c3d.org-samples',rel),'--verbose'],capture_output=True,text=True).stdout.splitlines()
    return [l.split()[0] for l in out[1:] if l.startswith('  ') and not l.strip().startswith(('excluded','warning','(')) and len(l.split())>1]
def side(s, names): return [s+n for n in names]
def pig_lower(shank='TIB', foot=('HEE','TOE'), pelvis=('LASI','RASI','LPSI','RPSI','SACR')):
    seg={'pelvis':list(pelvis)}; par={}
    for s,S in (('l','L'),('r','R')):
        seg[f'{s}_thigh']=side(S,['THI','KNE']); seg[f'{s}_shank']=side(S,[shank,'ANK']); seg[f'{s}_foot']=side(S,list(foot))
        par[f'{s}_thigh']='pelvis'; par[f'{s}_shank']=f'{s}_thigh'; par[f'{s}_foot']=f'{s}_shank'
    return seg,par
def pig_upper(seg,par,frm='FRM'):
    seg['head']=['LFHD','RFHD','LBHD','RBHD']; seg['thorax']=['C7','T10','CLAV','STRN','RBAK']
    par['head']='thorax'; par['thorax']='pelvis'
    for s,S in (('l','L'),('r','R')):
        seg[f'{s}_upperarm']=side(S,['UPA','ELB']); seg[f'{s}_forearm']=side(S,[frm,'WRA','WRB']); seg[f'{s}_hand']=side(S,['FIN'])
        par[f'{s}_upperarm']='thorax'; par[f'{s}_forearm']=f'{s}_upperarm'; par[f'{s}_hand']=f'{s}_forearm'
COMMON=(' Conventions as in the shared label maps: a joint marker goes to its proximal segment'
        ' (KNE thigh, ANK shank, ELB upper arm, WRA/WRB forearm); shoulder markers (SHO) ignored;'
        ' segment labels absent from the file dropped; computed points ignored.')
def write(rel, seg, par, notes, extra_ignore=(), prefix=''):
    have=labels(rel)
    strip=lambda l: l.split(':')[-1]
    byname={strip(l):l for l in have}
    segs={k:[byname[m] for m in v if m in byname] for k,v in seg.items()}
    segs={k:v for k,v in segs.items() if v}
    used={m for v in segs.values() for m in v}
    ign=sorted(l for l in have if l not in used)
    # parents skip absent segments
    pars={}
    for c,p in par.items():
        if c not in segs: continue
        while p is not None and p not in segs: p=par.get(p)
        if p is not None: pars[c]=p
    d=dict(file='c3d.org-samples/'+rel, segments=segs, parents=pars, ignore=ign, notes=notes+COMMON)
    path=os.path.join(OUT,'c3d.org-samples',rel+'.truth.json'); os.makedirs(os.path.dirname(path),exist_ok=True)
    json.dump(d,open(path,'w'),indent=1); open(path,'a').write('\n')
    print(rel, len(segs),'segments', len(used),'markers scored', len(ign),'ignored', 'missing:',[m for v in seg.values() for m in v if m not in byname][:12])

s,p=pig_lower(); pig_upper(s,p)
write('sample_32/vicon_zerowire.c3d',s,p,'Vicon Plug-in Gait full body (zero-wire EMG sample).')
s,p=pig_lower(foot=('TOE',)); s['thorax']=['C7','T10','CLAV','STRN']; p['thorax']='pelvis'
write('sample_23/Vicon_analysis.c3d',s,p,'Vicon, Plug-in Gait trunk and lower body.')
s,p=pig_lower(foot=('TOE',))
write('sample_03/gait-pig.c3d',s,p,'Vicon Plug-in Gait lower body; bone virtual points (xxxO/A/L/P) ignored.')
s,p=pig_lower()
write('sample_14/sample14.c3d',s,p,'Plug-in Gait lower body.')
s,p=pig_lower(shank='FIB')
write('sample_25/analogfpscale03.c3d',s,p,'Plug-in Gait lower body with FIB shank markers.')
write('sample_25/analogfpscale04.c3d',s,p,'Plug-in Gait lower body with FIB shank markers (second trial of the same subject).')
s,p=pig_lower(foot=('TOE',)); s['thorax']=['C7','LSC','RSC']; p['thorax']='pelvis'
write('sample_11/2198928.c3d',s,p,'Plug-in Gait lower body with C7 and sterno-clavicular markers; o_/x_/y_/z_ axis points ignored.')
# Helen Hayes (Motion Analysis): arms have one marker per joint (SHO, ELB, WRI) and define no segment: ignored.
def hh(toe):
    seg={'head':['THEA','FHEA','RHEA'],'pelvis':['RASI','LASI','VSAC']}; par={'head':None}
    for s_,S in (('l','L'),('r','R')):
        seg[f'{s_}_thigh']=[S+'THI',S+'KNE']; seg[f'{s_}_shank']=[S+'SHA',S+'ANK']; seg[f'{s_}_foot']=[S+'HEE',(S+'.TO' if toe=='.TO' else S+'TOE')]
        par[f'{s_}_thigh']='pelvis'; par[f'{s_}_shank']=f'{s_}_thigh'; par[f'{s_}_foot']=f'{s_}_shank'
    return seg,par
HHN='Motion Analysis Helen Hayes full body; the arms carry one marker per joint (SHO, ELB, WRI) and no segment of their own, so they and ROFF are not scored; V* virtual points and repeated labels ignored; head has no truth parent (no thorax markers).'
for rel in ['sample_00/Motion_Analysis_Corporation/Walk1.c3d','sample_00/Motion_Analysis_Corporation/Sample_Jump2.c3d']:
    s,p=hh('.TO'); p.pop('head'); write(rel,s,p,HHN)
s,p=hh('TOE'); p.pop('head'); s.pop('head')
write('sample_11/evart.c3d',s,p,'Motion Analysis EVaRT, Helen Hayes lower body scored; arm and shoulder markers not scored.')
# Innovative Sports Training lower body
seg={'pelvis':['RASI','LASI','VSAC','RPSI','LPSI']}; par={}
for s_,S in (('l','L'),('r','R')):
    seg[f'{s_}_thigh']=[S+'GRT',S+'THI',S+'LFC']; seg[f'{s_}_shank']=[S+'TTB',S+'SHA',S+'LMA']; seg[f'{s_}_foot']=[S+'PM1',S+'CAL',S+'TOE']
    par[f'{s_}_thigh']='pelvis'; par[f'{s_}_shank']=f'{s_}_thigh'; par[f'{s_}_foot']=f'{s_}_shank'
write('sample_00/Innovative_Sports_Training/Gait_with_EMG.c3d',seg,par,'Innovative Sports Training lower body: greater trochanter and lateral femoral condyle on the thigh, lateral malleolus on the shank; ROFF (an offset marker) not scored.')
# Codamotion gait wands
seg={'pelvis':['L.Sac.Wand','R.Sac.Wand','L.PSIS','L.ASIS','R.PSIS','R.ASIS']}; par={}
for S in ('L','R'):
    s_=S.lower()
    seg[f'{s_}_thigh']=[S+'.Post.Fem.',S+'.Ant.Fem.',S+'.Knee']; seg[f'{s_}_shank']=[S+'.Post.Tib.',S+'.Ant.Tib.',S+'.Ankle']; seg[f'{s_}_foot']=[S+'.Heel',S+'.Toe']
    par[f'{s_}_thigh']='pelvis'; par[f'{s_}_shank']=f'{s_}_thigh'; par[f'{s_}_foot']=f'{s_}_shank'
write('sample_00/Codamotion/codamotion_gaitwands_20150204.c3d',seg,par,'Codamotion lower body with femoral and tibial wands and sacral wands.')
# Qualisys hybrid clusters
seg={'pelvis':['R_ASIS','L_ASIS','SACRUM']}; par={}
for S in ('L','R'):
    s_=S.lower()
    seg[f'{s_}_thigh']=[f'{S}_THIGH_{i}' for i in range(1,5)]; seg[f'{s_}_shank']=[f'{S}_SHANK_{i}' for i in range(1,5)]; seg[f'{s_}_foot']=[S+'_HEEL',S+'_MT_1',S+'_MT_5']
    par[f'{s_}_thigh']='pelvis'; par[f'{s_}_shank']=f'{s_}_thigh'; par[f'{s_}_foot']=f'{s_}_shank'
for i in range(1,6):
    write(f'sample_26/Walking_Hybrid_1_{i}.c3d',seg,par,'Qualisys lower body with four-marker thigh and shank clusters; walk %d of five of one subject.'%i)
