function mpc = good3
% A 3-bus MATPOWER v2 case for nadir's bad-input catalogue (the bad variants differ in one place).
mpc.version = '2';
mpc.baseMVA = 100;
%	bus_i	type	Pd	Qd	Gs	Bs	area	Vm	Va	baseKV	zone	Vmax	Vmin
mpc.bus = [
	1	3	0	0	0	0	1	1	0	345	1	1.1	0.9;
	2	2	0	0	0	0	1	1	0	345	1	1.1	0.9;
	3	1	100	20	0	0	1	1	0	345	1	1.1	0.9;
];
%	bus	Pg	Qg	Qmax	Qmin	Vg	mBase	status
mpc.gen = [
	1	50	0	300	-300	1.02	100	1;
	2	50	0	300	-300	1.01	100	NaN;
];
%	fbus	tbus	r	x	b	rateA	rateB	rateC	ratio	angle	status
mpc.branch = [
	1	2	0	0.1	0	250	250	250	0	0	1;
	2	3	0	0.1	0	250	250	250	0	0	1;
	1	3	0	0.1	0	250	250	250	0	0	1;
];
