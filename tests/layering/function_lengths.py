#!/usr/bin/env python3
"""Lists the longest functions of the product code (common, env_server, actor, learner).

A function is a brace-balanced body whose opening brace follows a parameter list at namespace
or class level (lambdas count within their function); comments and string literals are
stripped first. Prints the N longest, in lines from signature's last line to closing brace,
and how many are over 120 lines.

    function_lengths.py SOURCE_DIR [N] [--max L]

With --max L it exits 1, naming each function over L lines (the house's rule is 120).
"""
import os, re, sys

def strip(text):
    # remove comments, strings, char literals (keep newlines)
    out=[];i=0;n=len(text)
    while i<n:
        c=text[i]
        if text.startswith('//',i):
            j=text.find('\n',i); j=n if j<0 else j; i=j; continue
        if text.startswith('/*',i):
            j=text.find('*/',i+2); j=n if j<0 else j+2; out.append('\n'*text.count('\n',i,j)); i=j; continue
        if text.startswith('R"',i):
            m=re.match(r'R"([^(]*)\(',text[i:])
            if m:
                end=')'+m.group(1)+'"'; j=text.find(end,i); j=n if j<0 else j+len(end)
                out.append('""'+'\n'*text.count('\n',i,j)); i=j; continue
        if c=='"' or (c=="'" and not (i>0 and (text[i-1].isalnum()))):
            q=c;j=i+1
            while j<n and text[j]!=q:
                if text[j]=='\\': j+=1
                j+=1
            out.append(q+q); i=j+1; continue
        out.append(c); i+=1
    return ''.join(out)
res=[]
args=sys.argv[1:]
limit=None
if '--max' in args:
    k=args.index('--max'); limit=int(args[k+1]); del args[k:k+2]
if not args or not os.path.isdir(args[0]):
    sys.exit("usage: function_lengths.py SOURCE_DIR [N] [--max L]")
root=args[0]
top_n=int(args[1]) if len(args)>1 else 10
for top in ("common","env_server","actor","learner"):
    for r,_,names in os.walk(os.path.join(root,top)):
        for nm in names:
            if not nm.endswith(('.cpp','.hpp')): continue
            p=os.path.join(r,nm); t=strip(open(p,errors='replace').read())
            # scan braces; classify each '{' by preceding text since last ; { }
            stack=[]; last=0; line=1; i=0
            lines_at=[0]
            for k,ch in enumerate(t):
                if ch=='\n': line+=1
                if ch in ';{}':
                    if ch=='{':
                        pre=t[last:k]
                        kind='block'
                        inside_fn=any(s[0]=='fn' or s[0]=='lambda' for s in stack)
                        ps=pre.strip()
                        if re.search(r'\bnamespace\b',ps) or ps.startswith('extern "'): kind='ns'
                        elif re.search(r'\b(class|struct|union|enum)\b[^()]*$',ps): kind='class'
                        elif not inside_fn and re.search(r'\)\s*(const)?\s*(noexcept)?\s*(override)?\s*(final)?\s*(->[^{]*)?$',ps) and not re.search(r'^(if|for|while|switch|catch)\b',ps.split('\n')[-1].strip()):
                            kind='fn'
                        elif inside_fn and re.search(r'\]\s*(\([^)]*\))?\s*(mutable)?\s*(->[^{]*)?$',ps): kind='lambda'
                        # name
                        name=' '.join(ps.split())[-100:]
                        stack.append((kind,line,name))
                    elif ch=='}':
                        if stack:
                            kind,l0,name=stack.pop()
                            if kind=='fn': res.append((line-l0+1,os.path.relpath(p,root),l0,name))
                    last=k+1
res.sort(reverse=True)
for x in res[:top_n]: print(x[0], f"{x[1]}:{x[2]}", x[3][-70:])
print("over 120:",sum(1 for x in res if x[0]>120))
if limit is not None:
    over=[x for x in res if x[0]>limit]
    for x in over: print(f"too long: {x[1]}:{x[2]} is {x[0]} lines (at most {limit})", file=sys.stderr)
    if not res: sys.exit(f"no functions found under {root}")
    sys.exit(1 if over else 0)
