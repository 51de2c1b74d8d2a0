import sys,json
for line in sys.stdin:
    if line.startswith('{'):
        r=json.loads(line); print(r['change'], 'ranks', r['ranks'], 'disks', r['disks'])
        for row in r['rows']: print('  %6d dx %.1e dy %.1e domega %.1e (max omega %.1f, fall %.2e)'%(row['step'],row['mirror_dx_m'],row['mirror_dy_m'],row['mirror_domega'],row['max_omega'],row['fall_m']))
