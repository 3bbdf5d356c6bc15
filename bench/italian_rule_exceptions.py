#!/usr/bin/env python3
"""Find where festival's Italian lexicon reads a letter differently from our rules.

Usage: python3 bench/italian_rule_exceptions.py KIND [--rules FILE] [--min-gain 8]
  KIND: s (a single s between vowels: s or z), i (i before a vowel: the vowel i or the glide j),
        u (u before a vowel: u or w), z (z or zz: ts or dz, single or long).

Reads /usr/share/festival/dicts/ifd/lex.out (package festlex-ifd), keeps the TUNE half of its
words (CRC-32 of the word even, as bench/italian_g2p_eval.py --split tune), lines each word's
letters of KIND up with festival's phones, and reads the same words with the rule table
(core/data/lang/it/letter_rules.tsv by default; this script has its own copy of the matcher of
core/src/nrl_rules.cpp, enough for Italian). It then chooses, greedily, the contexts (up to five
letters on each side, _ the word boundary) where writing festival's reading instead of the rules'
fixes the most words of the tune half, at least --min-gain more than it breaks, and prints them as
rule lines (GROUP LEFT MATCH RIGHT OUTPUT # gain (right/matched)) in the order they must come: at
the top of the letter's group in letter_rules.tsv, where the generated blocks are marked. On stderr
it prints the gain on the TEST half too, which the rules were not chosen on.
Festival's reading of these letters depends on the word's stress and history, which spelling
does not show; the contexts stand in for it (an ending such as -ìa, a prefix such as ri-, a stem).
"""
import argparse
import collections
import os
import re
import sys
import unicodedata
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
LEX = "/usr/share/festival/dicts/ifd/lex.out"
VL = "aeiou"
VP = set("a e E i o O u".split())
HALF = 0


def lexicon():
    """word -> [(syllable phones with stress marks, stressed)], the first homograph's."""
    entries = {}
    pat = re.compile(r'^\("([^"]+)" \S+ \((.*)\)\)\s*$')
    with open(LEX, encoding="latin-1") as f:
        for line in f:
            m = pat.match(line)
            if not m or m.group(1) in entries:
                continue
            sylls = re.findall(r"\(\(([^()]*)\) ([01])\)", m.group(2))
            entries[m.group(1)] = [(s.split(), int(st)) for s, st in sylls]
    return entries


def fold(w):
    return "".join(c for c in unicodedata.normalize("NFD", w) if not unicodedata.combining(c))


def tune(w):
    return zlib.crc32(w.encode("utf-8")) % 2 == HALF


VOW=set("AEIOU")
def isc(c): return c.isalpha() and c.isupper() and c not in VOW
VOI=set("BDVGJLMNRWZ")
def lm(pat,t,pos):
    for p in reversed(pat):
        ch=t[pos] if 0<=pos<len(t) else "\0"
        if p.isupper() or p in " '":
            if ch!=p: return False
            pos-=1; continue
        if p=="#":
            if ch not in VOW: return False
            pos-=1
            while 0<=pos<len(t) and t[pos] in VOW: pos-=1
        elif p==":":
            while 0<=pos<len(t) and isc(t[pos]): pos-=1
        elif p=="^":
            if not isc(ch): return False
            pos-=1
        elif p==".":
            if ch not in VOI: return False
            pos-=1
        elif p=="+":
            if ch not in "EIY": return False
            pos-=1
        else: return False
    return True
def rm(pat,t,pos):
    for p in pat:
        ch=t[pos] if 0<=pos<len(t) else "\0"
        if p.isupper() or p in " '":
            if ch!=p: return False
            pos+=1; continue
        if p=="#":
            if ch not in VOW: return False
            pos+=1
            while pos<len(t) and t[pos] in VOW: pos+=1
        elif p==":":
            while pos<len(t) and isc(t[pos]): pos+=1
        elif p=="^":
            if not isc(ch): return False
            pos+=1
        elif p==".":
            if ch not in VOI: return False
            pos+=1
        elif p=="+":
            if ch not in "EIY": return False
            pos+=1
        else: return False
    return True
def load(path):
    """The rule table: group -> [(left, match, right, output)] in file order."""
    g={}
    for line in open(path,encoding="utf-8"):
        line=line.rstrip("\n")
        if not line or line.startswith("#"): continue
        f=line.split("\t")
        grp,l,m,r,o=f[:5]
        g.setdefault(grp,[]).append((l.replace("_"," "),m.replace("_"," "),r.replace("_"," "),o))
    return g
def apply(g,word):
    t=" "+word.upper()+" "; i=1; steps=[]
    while i<len(t)-1:
        c=t[i]; grp=c if c.isalpha() else "punct"
        for l,m,r,o in g.get(grp,[]):
            if t.startswith(m,i) and lm(l,t,i-1) and rm(r,t,i+len(m)):
                steps.append((i-1,len(m),o)); i+=len(m); break
        else:
            steps.append((i-1,1,"?")); i+=1
    return steps


def items_for(kind, e):
    out=[]
    for w0,sy in e.items():
        if not re.fullmatch(r"[a-zàèéìíòóùú]+",w0) or not tune(w0): continue
        w=fold(w0)
        ph=[p.rstrip("1") for s,_ in sy for p in s]
        if kind=="s":
            Ls=[k for k in range(len(w)) if w[k]=="s" and not (k+1<len(w) and w[k+1]=="s") and not (k>0 and w[k-1]=="s") and not (k+1<len(w) and w[k+1]=="c" and k+2<len(w) and w[k+2] in "ei")]
            Ps=[k for k in range(len(ph)) if ph[k] in("s","z") and not (k+1<len(ph) and ph[k+1]==ph[k]) and not (k>0 and ph[k-1]==ph[k])]
            if len(Ls)!=len(Ps): continue
            for a,b in zip(Ls,Ps):
                if 0<a<len(w)-1 and w[a-1] in VL and w[a+1] in VL: out.append((w,a,1,ph[b]))
        elif kind=="i":
            if re.search(r"(c|g|q)i[aeiou]",w): continue
            L=[k for k in range(len(w)-1) if w[k]=="i" and w[k+1] in VL]
            P=[k for k in range(len(ph)) if ph[k]=="j" or (ph[k]=="i" and k+1<len(ph) and ph[k+1] in VP)]
            if len(L)!=len(P): continue
            for a,b in zip(L,P): out.append((w,a,1,"j" if ph[b]=="j" else "i"))
        elif kind=="u":
            L=[k for k in range(len(w)-1) if w[k]=="u" and w[k+1] in VL and not (k>0 and w[k-1]=="q")]
            P=[k for k in range(len(ph)) if ph[k]=="w" or (ph[k]=="u" and k+1<len(ph) and ph[k+1] in VP)]
            Lq=[k for k in range(len(w)-1) if w[k]=="u" and w[k+1] in VL and k>0 and w[k-1]=="q"]
            # drop w's from qu
            if len(L)+len(Lq)!=len(P): continue
            allL=sorted(L+Lq)
            for a,b in zip(allL,P):
                if a in L: out.append((w,a,1,"w" if ph[b]=="w" else "u"))
        elif kind=="z":
            L=[]; k=0
            while k<len(w):
                if w[k]=="z":
                    n=2 if k+1<len(w) and w[k+1]=="z" else 1
                    L.append((k,n)); k+=n
                else: k+=1
            P=[]; k=0
            while k<len(ph):
                if ph[k] in("ts","dz"):
                    n=2 if k+1<len(ph) and ph[k+1]==ph[k] else 1
                    P.append(" ".join([ph[k]]*n)); k+=n
                else: k+=1
            if len(L)!=len(P): continue
            for (a,n),lab in zip(L,P): out.append((w,a,n,lab))
    return out

def withcur(items,g):
    out=[]; cache={}
    for w,a,n,lab in items:
        if w not in cache: cache[w]={s[0]:s for s in apply(g,w)}
        st=cache[w].get(a)
        if st is None or st[1]!=n: continue
        out.append((w,a,n,lab,st[2]))
    return out
def learn(items,mingain,maxlen=5):
    cands=collections.defaultdict(list)
    for idx,(w,a,n,lab,cur) in enumerate(items):
        p=" "+w+" "; A=a+1
        for l in range(1,maxlen+1):
            if A-l<0: break
            left=p[A-l:A]
            for r in range(1,maxlen+1):
                if A+n+r>len(p): break
                right=p[A+n:A+n+r]
                cands[(left,w[a:a+n],right)].append(idx)
                if right.endswith(" "): break
            if left.startswith(" "): break
    cur=[x[4] for x in items]; lab=[x[3] for x in items]
    done=bytearray(len(items)); rules=[]
    cands={k:v for k,v in cands.items() if len(v)>=mingain}
    while True:
        best=None
        for key,v in cands.items():
            live=[i for i in v if not done[i]]
            if len(live)<mingain: continue
            cc=collections.Counter(lab[i] for i in live)
            for tgt,k in cc.items():
                old=sum(1 for i in live if cur[i]==lab[i])
                gain=k-old
                # prefer shorter context on ties
                sc=(gain,-len(key[0])-len(key[2]))
                if gain>=mingain and (best is None or sc>best[0]): best=(sc,key,tgt,live,k,len(live))
        if best is None: break
        sc,key,tgt,live,k,tot=best
        rules.append((key,tgt,sc[0],k,tot))
        for i in live: done[i]=1; cur[i]=tgt
    return rules
def gain_on(rules,items):
    g=0
    for w,a,n,lab,cur in items:
        p=" "+w+" "; A=a+1
        for (l,m,r),tgt,*_ in rules:
            if w[a:a+n]==m and A-len(l)>=0 and p[A-len(l):A]==l and p[A+n:A+n+len(r)]==r:
                g+=(tgt==lab)-(cur==lab); break
    return g

def main():
    global HALF
    ap = argparse.ArgumentParser()
    ap.add_argument("kind", choices=("s", "i", "u", "z"))
    ap.add_argument("--rules", default=os.path.join(ROOT, "core/data/lang/it/letter_rules.tsv"))
    ap.add_argument("--min-gain", type=int, default=8)
    args = ap.parse_args()
    g = load(args.rules)
    e = lexicon()
    HALF = 0
    tr = withcur(items_for(args.kind, e), g)
    HALF = 1
    te = withcur(items_for(args.kind, e), g)
    print("items: tune %d, test %d; the rules read %.2f%% and %.2f%% of them right"
          % (len(tr), len(te), 100.0 * sum(x[3] == x[4] for x in tr) / len(tr),
             100.0 * sum(x[3] == x[4] for x in te) / len(te)), file=sys.stderr)
    rules = learn(tr, args.min_gain)
    print("%d exceptions: %d more right on the tune half, %d on the test half"
          % (len(rules), sum(r[2] for r in rules), gain_on(rules, te)), file=sys.stderr)
    for (l, m, r), tgt, gn, k, tot in rules:
        print("%s\t%s\t%s\t%s\t%s\t# +%d (%d/%d)" % (m[0].upper(), l.upper().replace(" ", "_"), m.upper(),
                                                 r.upper().replace(" ", "_"), tgt, gn, k, tot))


if __name__ == "__main__":
    main()
