-- seewhy KB schema version 1 (sqlite), as kb/schema.py created it; the fixture for the
-- upgrade test (tests/kb/test_migrations.py).  Frozen: do not edit.
CREATE TABLE schema_version (
	version INTEGER NOT NULL, 
	applied VARCHAR(40) NOT NULL, 
	PRIMARY KEY (version)
);
CREATE TABLE transactions (
	txid INTEGER NOT NULL, 
	actor VARCHAR(200) NOT NULL, 
	source VARCHAR(20) NOT NULL, 
	time VARCHAR(40) NOT NULL, 
	note TEXT, 
	undoes INTEGER, 
	PRIMARY KEY (txid)
);
CREATE TABLE changes (
	seq INTEGER NOT NULL, 
	txid INTEGER NOT NULL, 
	op VARCHAR(40) NOT NULL, 
	framework VARCHAR(400), 
	"before" TEXT, 
	"after" TEXT, 
	actor VARCHAR(200) NOT NULL, 
	time VARCHAR(40) NOT NULL, 
	PRIMARY KEY (seq), 
	FOREIGN KEY(txid) REFERENCES transactions (txid)
);
CREATE INDEX ix_changes_txid ON changes (txid);
CREATE TABLE frameworks (
	id INTEGER NOT NULL, 
	name VARCHAR(400) NOT NULL, 
	created_tx INTEGER NOT NULL, 
	revision INTEGER NOT NULL, 
	PRIMARY KEY (id), 
	CONSTRAINT uq_framework_name UNIQUE (name), 
	FOREIGN KEY(created_tx) REFERENCES transactions (txid)
);
CREATE TABLE arguments (
	id INTEGER NOT NULL, 
	framework_id INTEGER NOT NULL, 
	name TEXT NOT NULL, 
	label TEXT, 
	premises TEXT, 
	conclusion TEXT, 
	weight FLOAT, 
	kind VARCHAR(100), 
	source VARCHAR(20) NOT NULL, 
	actor VARCHAR(200), 
	created_tx INTEGER NOT NULL, 
	retracted_tx INTEGER, 
	PRIMARY KEY (id), 
	FOREIGN KEY(framework_id) REFERENCES frameworks (id)
);
CREATE INDEX ix_arguments_created ON arguments (created_tx);
CREATE INDEX ix_arguments_retracted ON arguments (retracted_tx);
CREATE UNIQUE INDEX uq_live_argument ON arguments (framework_id, name) WHERE retracted_tx IS NULL;
CREATE TABLE facts (
	id INTEGER NOT NULL, 
	framework_id INTEGER, 
	subject TEXT NOT NULL, 
	predicate TEXT NOT NULL, 
	object TEXT NOT NULL, 
	confidence FLOAT, 
	provenance VARCHAR(20) NOT NULL, 
	actor VARCHAR(200), 
	created_tx INTEGER NOT NULL, 
	retracted_tx INTEGER, 
	PRIMARY KEY (id), 
	FOREIGN KEY(framework_id) REFERENCES frameworks (id)
);
CREATE INDEX ix_facts_subject ON facts (subject);
CREATE TABLE relations (
	id INTEGER NOT NULL, 
	framework_id INTEGER NOT NULL, 
	kind VARCHAR(10) NOT NULL, 
	src TEXT NOT NULL, 
	dst TEXT NOT NULL, 
	weight FLOAT, 
	provenance VARCHAR(20) NOT NULL, 
	actor VARCHAR(200), 
	created_tx INTEGER NOT NULL, 
	retracted_tx INTEGER, 
	PRIMARY KEY (id), 
	FOREIGN KEY(framework_id) REFERENCES frameworks (id)
);
CREATE INDEX ix_relations_created ON relations (created_tx);
CREATE INDEX ix_relations_retracted ON relations (retracted_tx);
CREATE UNIQUE INDEX uq_live_relation ON relations (framework_id, kind, src, dst) WHERE retracted_tx IS NULL;
